// `silbench picking` end to end: bad scenes and options exit 2 and write nothing; the same seed
// gives the same bytes; over a fixed set of seeded clusters the method's success within R2 and
// its mean 3D error stay within the bounds stated here.
#include "silbench/experiments/jobs/picking_job.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/experiments/formats/litchi_formats.h"
#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kScene = SourceDir() + "/scenes/litchi_bench.yaml";

int Picking(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " picking " + args, "picking_last.log", out);
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(PickingJobTest, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = ScratchDir("picking_bad");
  const std::string bad = SourceDir() + "/tests/data/bad_litchi/";
  const std::pair<std::string, std::string> cases[] = {
      {"unknown_key.yaml", ":3: key 'cluster.fruits_mn': unknown key"},
      {"bad_range.yaml", ":3: key 'cluster.fruit_mass.max': must be in [0.03, 1]"},
      {"bad_disparities.yaml", ":3: key 'picking.sgbm_num_disparities': must be a multiple of 16"},
      {"no_bench.yaml", "key 'bench': missing"},
      {"disparities_miss_depth.yaml",
       ":5: key 'picking.sgbm_min_disparity': the SGBM search [256, 272) px"},
      {"cluster_behind_rig.yaml", ":3: key 'cluster.anchor': the cluster reaches to"},
      {"segmenter_missing_model.yaml", ":4: key 'picking.segmenter.model': " + bad +
                                           "no_such_segmenter.onnx: model file not found"}};
  for (const auto& [file, message] : cases) {
    std::string log;
    EXPECT_EQ(Picking(bad + file + " --out " + dir + "/out", &log), 2) << file;
    EXPECT_NE(log.find(message), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir + "/out"));
  }
  std::string log;
  EXPECT_EQ(Picking(kScene + " --out " + dir + "/out --clusters 0", &log), 2) << log;
  EXPECT_EQ(Picking(kScene + " --out " + dir + "/out --method best", &log), 2) << log;
  // Valid as written, out of range once scaled to a camera's view (3 px x 40 > 100 px).
  EXPECT_EQ(Picking(kScene + " --out " + dir + "/out --set picking.pixel_scale=40", &log), 2);
  EXPECT_NE(log.find("key 'picking.pixel_scale': the stereo camera's pixel scale 40 takes "
                     "picking.normals_contour_step_px out of range: must be in [1, 100], got 120"),
            std::string::npos)
      << log;
  EXPECT_EQ(Picking(kScene + " --out " + dir + "/out --set cluster.fruits_max=99", &log), 2) << log;
  EXPECT_NE(log.find("--set cluster.fruits_max=99"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

// `auto` (the default) derives the SGBM search from where the cluster can hang: the range holds
// every disparity a stem or fruit can have, at 1 m and with the rig moved back to 3 m; a range
// that is set is kept.
TEST(PickingJobTest, DisparityRangeFollowsTheScenesDepths) {
  for (const char* y : {"-1.0", "-3.0", "-2.2"}) {
    silbench::bench::SceneLoadOptions load;
    load.overrides = {std::string("stereo.position=[-0.055,") + y + ",1.30]"};
    const silbench::bench::LitchiBenchConfig c = silbench::bench::LoadLitchiScene(kScene, load);
    const silbench::bench::SceneDepthRange r = silbench::bench::DepthRangeOf(c);
    const perception::SgbmConfig& g = c.picking.sgbm;
    EXPECT_LE(g.min_disparity, r.Disparity(r.far_m)) << y;
    EXPECT_GT(g.min_disparity + 16, r.Disparity(r.far_m)) << y;
    EXPECT_GE(g.min_disparity + g.num_disparities, r.Disparity(r.near_m)) << y;
    EXPECT_LT(g.min_disparity + g.num_disparities - 16, r.Disparity(r.near_m)) << y;
    EXPECT_EQ(g.num_disparities % 16, 0) << y;
  }
  const silbench::bench::LitchiBenchConfig def = silbench::bench::LoadLitchiScene(kScene);
  EXPECT_EQ(def.picking.sgbm.min_disparity, 320);  // 0.77..1.23 m: 325..519 px
  EXPECT_EQ(def.picking.sgbm.num_disparities, 208);
  silbench::bench::SceneLoadOptions set;
  set.overrides = {"picking.sgbm_min_disparity=256", "picking.sgbm_num_disparities=256"};
  const silbench::bench::LitchiBenchConfig c = silbench::bench::LoadLitchiScene(kScene, set);
  EXPECT_EQ(c.picking.sgbm.min_disparity, 256);
  EXPECT_EQ(c.picking.sgbm.num_disparities, 256);
}

// The pixel constants are for a fruit 127 px across (the stereo camera at 1 m): `auto` scales
// them to each camera's view (1 for the default stereo rig, fx 931 px at 0.6 m for the RGB-D
// camera, a third for the rig at 3 m); a number is taken for both.
TEST(PickingJobTest, PixelConstantsScaleWithEachCamerasView) {
  const silbench::bench::LitchiBenchConfig def = silbench::bench::LoadLitchiScene(kScene);
  EXPECT_DOUBLE_EQ(def.picking.stereo_pixel_scale, 1.0);
  EXPECT_NEAR(def.picking.rgbd_pixel_scale, 931.2 / 0.6 / 3636.0, 1e-3);
  silbench::bench::SceneLoadOptions far;
  far.overrides = {"stereo.position=[-0.055,-3.0,1.30]"};
  EXPECT_NEAR(silbench::bench::LoadLitchiScene(kScene, far).picking.stereo_pixel_scale, 1.0 / 3.0,
              1e-12);
  far.overrides.push_back("picking.pixel_scale=1");
  const silbench::bench::LitchiBenchConfig one = silbench::bench::LoadLitchiScene(kScene, far);
  EXPECT_EQ(one.picking.stereo_pixel_scale, 1.0);
  EXPECT_EQ(one.picking.rgbd_pixel_scale, 1.0);
  const perception::KmeansHarrisConfig k = def.picking.method.Scaled(0.5);
  EXPECT_DOUBLE_EQ(k.circle_radius, 6.0);
  EXPECT_DOUBLE_EQ(k.min_region_area, 100.0);
  EXPECT_DOUBLE_EQ(k.hough_min_length, 6.0);
  EXPECT_EQ(k.hough_threshold, 8);
  EXPECT_EQ(k.peak_separation, def.picking.method.peak_separation);  // bins do not scale
  EXPECT_DOUBLE_EQ(k.roi_width, def.picking.method.roi_width);       // nor fractions
}

// The fault-tolerant cut on a constructed main stem (vertical, branch at z = 1.0 m, fork at
// 0.9 m, P' 15 mm above it): the jaws (r1 = 10 mm) pick it anywhere on the stem, the second
// cut's 10 mm shear towards P' recovers a point up to 20 mm off, nothing further.
TEST(PickingJobTest, FaultTolerantCutClosesOnTheMainStemFirstOrSecondTime) {
  const std::vector<Eigen::Vector3d> stem = {{0, 0, 1.0}, {0, 0, 0.95}, {0, 0, 0.9}};
  const Eigen::Vector3d truth(0, 0, 0.915);
  silbench::bench::PickingScoringConfig s;
  ASSERT_DOUBLE_EQ(s.r1, 0.010);
  ASSERT_DOUBLE_EQ(s.second_cut_stroke, 0.010);
  using silbench::bench::FaultTolerantCut;
  EXPECT_EQ(bench::FaultTolerantCut({0.005, 0, 0.96}, truth, stem, s), 1);  // 45 mm above P', on it
  EXPECT_EQ(bench::FaultTolerantCut({0, 0.009, 0.915}, truth, stem, s), 1);
  EXPECT_EQ(bench::FaultTolerantCut({0.015, 0, 0.915}, truth, stem, s), 2);  // 15 mm off
  EXPECT_EQ(bench::FaultTolerantCut({0.0195, 0, 0.915}, truth, stem, s), 2);
  EXPECT_EQ(bench::FaultTolerantCut({0.0215, 0, 0.915}, truth, stem, s), 0);
  EXPECT_EQ(bench::FaultTolerantCut({0, 0, 0.885}, truth, stem, s), 2);  // below the fork: a stalk
  EXPECT_EQ(bench::FaultTolerantCut({0.03, 0, 0.915}, truth, stem, s), 0);
  s.second_cut_stroke = 0.0;
  EXPECT_EQ(bench::FaultTolerantCut({0.015, 0, 0.915}, truth, stem, s), 0);
  s.second_cut_stroke = 0.025;
  EXPECT_EQ(bench::FaultTolerantCut({0.03, 0, 0.915}, truth, stem, s), 2);
}

// The same seed gives the same files, in one process or on two workers (each cluster's result
// goes through a file; doubles must survive it exactly), and the workers leave nothing behind.
TEST(PickingJobTest, SameSeedGivesIdenticalFiles) {
  const std::string dir = ScratchDir("picking_repeat");
  std::string log;
  ASSERT_EQ(Picking(kScene + " --clusters 2 --images --jobs 1 --out " + dir + "/a", &log), 0)
      << log;
  ASSERT_EQ(Picking(kScene + " --clusters 2 --images --jobs 2 --out " + dir + "/b", &log), 0)
      << log;
  for (const char* f : {"clusters.csv", "fruits.csv", "summary.json", "images/cluster_000.png",
                        "images/cluster_001.png"}) {
    const std::string a = Read(dir + "/a/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == Read(dir + "/b/" + f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir + "/b/.work"));
  EXPECT_EQ(Picking(kScene + " --clusters 2 --jobs 300 --out " + dir + "/c", &log), 2) << log;
  EXPECT_NE(log.find("--jobs"), std::string::npos) << log;
  const std::string csv = Read(dir + "/a/clusters.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header + 2 clusters x 3 methods
}

// Six seeded clusters of the default scene (seed 1). Measured on this machine (Mesa 22.3.6
// llvmpipe, OpenCV 4.6): K-means/Harris found a point in 5/6, within R2 (20 mm) 3/6, mean 3D
// error of the matched points 20.9 mm; mid-line within R2 2/6 (with stems and fruits colliding,
// 2026-12-18: 5/6, 4/6, 19.0 mm; mid-line 3/6). The bounds leave room for one cluster to change
// its outcome (and 9 mm on the mean).
TEST(PickingJobTest, RegressionOverSixSeededClusters) {
  const silbench::bench::LitchiBenchConfig config = silbench::bench::LoadLitchiScene(kScene);
  experiments::PickingJobOptions o;
  o.clusters = 6;
  std::ostringstream log;
  silbench::bench::FruitLocalisation fruits;
  const auto rows = experiments::RunPickingJob(config, o, log, &fruits);
  ASSERT_EQ(rows.size(), 18u);  // three methods
  int kh_found = 0, kh_r2 = 0, mid_r2 = 0, kh_matched = 0, nv_found = 0, nv_r2 = 0, nv_typed = 0;
  double kh_err = 0.0;
  for (const auto& r : rows) {
    EXPECT_TRUE(r.settled) << "cluster " << r.cluster;
    // The RGB-D depth comes from the cluster, never from the backdrop 1 m behind it (which gave
    // mid-line points in the air 0.70 m mean error before structure_depth.h).
    if (r.rgbd_found) {
      EXPECT_LT(r.rgbd_err_m, 0.15) << "cluster " << r.cluster;
      EXPECT_NE(r.rgbd_depth_source, perception::DepthSource::kNone);
    }
    if (r.method == perception::PickingMethod::kKmeansHarris) {
      kh_found += r.found;
      kh_r2 += r.within_r2;
      if (r.stereo_matched) {
        ++kh_matched;
        kh_err += r.err_m;
      }
    } else if (r.method == perception::PickingMethod::kNormals) {
      nv_found += r.found;
      nv_r2 += r.within_r2;
      nv_typed += r.pred_type == 'A' || r.pred_type == 'B';
    } else {
      mid_r2 += r.within_r2;
    }
  }
  std::printf(
      "kmeans_harris: found %d/6, within R2 %d/6, mean 3D error %.4f m; midline R2 %d/6; "
      "normals found %d/6, R2 %d/6\n",
      kh_found, kh_r2, kh_matched ? kh_err / kh_matched : 0.0, mid_r2, nv_found, nv_r2);
  // The instance-mask method finds a point and a type on every cluster (its figures over 20
  // clusters are in docs/commands/picking.md).
  EXPECT_EQ(nv_found, 6);
  EXPECT_EQ(nv_typed, 6);
  EXPECT_GE(kh_found, 4);
  EXPECT_GE(kh_r2, 2);
  // A point within R1 of P' is on the stem: the first cut picks it.
  for (const auto& r : rows)
    if (r.within_r1) {
      EXPECT_EQ(r.cut, 1) << "cluster " << r.cluster;
    }
  ASSERT_GT(kh_matched, 0);
  EXPECT_LT(kh_err / kh_matched, 0.030);
  // The RGB-D fruit localisation: one record per true fruit. Measured (stems and fruits
  // colliding): 39 fruits, 0.500 of those at least half visible located (0.436 of all), 0.17
  // false fruits per cluster, median error 1.6 mm, p90 20 mm (an instance holding two fruits
  // takes the nearer one's depth).
  std::map<std::string, double> f;
  for (const auto& [k, v] : silbench::bench::FruitMetrics(fruits)) f[k] = v;
  std::printf(
      "fruits %zu: located %.3f (visible %.3f), false/cluster %.2f, err median %.4f m, "
      "p90 %.4f m\n",
      fruits.fruits.size(), f["fruit_located_rate"], f["fruit_located_rate_visible"],
      f["fruit_false_per_cluster"], f["fruit_err_m_median"], f["fruit_err_m_p90"]);
  int true_fruits = 0;
  for (const auto& r : rows)
    if (r.method == perception::PickingMethod::kKmeansHarris) true_fruits += r.fruits;
  EXPECT_EQ(static_cast<int>(fruits.fruits.size()), true_fruits);
  EXPECT_GE(f["fruit_located_rate_visible"], 0.35);
  EXPECT_LT(f["fruit_err_m_median"], 0.010);
  EXPECT_LE(f["fruit_false_per_cluster"], 1.0);
  // The same clusters again: byte-identical records.
  std::ostringstream log2;
  EXPECT_EQ(experiments::PickingSummaryJson(config, rows),
            experiments::PickingSummaryJson(config, experiments::RunPickingJob(config, o, log2)));
}

// A rig whose right camera is mounted 0.5 deg off: the nominal calibration cannot know it, the
// lab's procedure measures it (its RMS and baseline go into summary.json), so its 3D errors
// are several times smaller.
TEST(PickingJobTest, CalibrationByProcedureMeasuresTheMountingError) {
  silbench::bench::SceneLoadOptions load;
  load.overrides = {"stereo.error_rotation_deg=0.5"};
  silbench::bench::LitchiBenchConfig config = silbench::bench::LoadLitchiScene(kScene, load);
  ASSERT_EQ(config.picking.stereo_calibration, perception::StereoCalibrationSource::kProcedure);
  experiments::PickingJobOptions o;
  o.clusters = 2;
  o.method = "kmeans_harris";
  o.out_dir = silbench::testing::ScratchDir("picking_calibration") + "/out";
  std::ostringstream log;
  const auto procedure = experiments::RunPickingJob(config, o, log);
  const nlohmann::json summary = nlohmann::json::parse(io::ReadFile(o.out_dir + "/summary.json"));
  const nlohmann::json& cal = summary.at("stereo_calibration");
  EXPECT_EQ(cal.at("source"), "procedure");
  EXPECT_EQ(cal.at("views_used").get<int>(), cal.at("views").get<int>());
  EXPECT_LT(cal.at("rms_px").get<double>(), 0.5);
  EXPECT_NEAR(cal.at("baseline_m").get<double>(), 0.110, 0.0011);
  config.picking.stereo_calibration = perception::StereoCalibrationSource::kNominal;
  o.out_dir.clear();
  const auto nominal = experiments::RunPickingJob(config, o, log);
  double err_p = 0, err_n = 0;
  int n = 0;
  for (std::size_t i = 0; i < procedure.size(); ++i) {
    if (!procedure[i].stereo_matched || !nominal[i].stereo_matched) continue;
    err_p += procedure[i].err_m;
    err_n += nominal[i].err_m;
    ++n;
  }
  ASSERT_GT(n, 0);
  std::printf("3D error, 0.5 deg mounting error: procedure %.4f m, nominal %.4f m (%d points)\n",
              err_p / n, err_n / n, n);
  EXPECT_LT(err_p, 0.5 * err_n);
}

// The default rig as built (its tolerances and lenses, no extra mounting error): a calibration
// contributes the systematic part of the 3D error, so the procedure's and the nominal
// calibration's points differ, and the nominal one, which knows no tolerance, errs more.
TEST(PickingJobTest, TheRigAsBuiltSeparatesProcedureFromNominalCalibration) {
  silbench::bench::LitchiBenchConfig config = silbench::bench::LoadLitchiScene(kScene);
  experiments::PickingJobOptions o;
  o.clusters = 4;
  o.method = "kmeans_harris";
  std::ostringstream log;
  const auto procedure = experiments::RunPickingJob(config, o, log);
  config.picking.stereo_calibration = perception::StereoCalibrationSource::kNominal;
  const auto nominal = experiments::RunPickingJob(config, o, log);
  double err_p = 0, err_n = 0, apart = 0;
  int n = 0;
  for (std::size_t i = 0; i < procedure.size(); ++i) {
    if (!procedure[i].stereo_matched || !nominal[i].stereo_matched) continue;
    err_p += procedure[i].err_m;
    err_n += nominal[i].err_m;
    apart += (Eigen::Vector3d(procedure[i].pred_x, procedure[i].pred_y, procedure[i].pred_z) -
              Eigen::Vector3d(nominal[i].pred_x, nominal[i].pred_y, nominal[i].pred_z))
                 .norm();
    ++n;
  }
  ASSERT_GT(n, 0);
  std::printf("3D error as built: procedure %.4f m, nominal %.4f m, points %.4f m apart (%d)\n",
              err_p / n, err_n / n, apart / n, n);
  EXPECT_GT(apart / n, 0.003);
  EXPECT_LT(err_p, err_n);
}

}  // namespace
}  // namespace silbench
