#include "silbench/experiments/jobs/picking_job.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <utility>

#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/loop/picking_truth.h"
#include "silbench/bench/loop/stereo_rig_calibration.h"
#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/statistics.h"
#include "silbench/experiments/formats/litchi_formats.h"
#include "silbench/experiments/report/picking_draw.h"
#include "silbench/experiments/workers/worker_pool.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"
#include "silbench/perception/picking/fruit_instances.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/perception/picking/structure_depth.h"
#include "silbench/perception/stereo/sgbm_matcher.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"

namespace silbench::experiments {
namespace {

constexpr std::uint64_t kPickingStream = 0x7069636b;  // "pick"

// The RGB-D path (paper 001): the point's depth from the structure it lies on (never from the
// background behind a point in the air: structure_depth.h), back-projected.
perception::StructureDepth RgbdPoint(const sim::RgbdFrame& f, const perception::PickingResult& r,
                                     const perception::ClusterSegmentation& seg,
                                     const perception::PickingConfig& p, Eigen::Vector3d* out) {
  if (!seg.found) return {};
  const perception::StructureDepth d = perception::DepthOnStructure(
      f.depth, seg.mask, r.point, {p.disparity.window, p.fruit_radius_offset, p.rgbd_depth_band});
  if (!d.valid) return d;
  const CameraIntrinsics& k = f.camera.intrinsics;
  *out = f.camera.X_WC *
         Eigen::Vector3d((r.point.x() - k.cx) * d.z / k.fx, (r.point.y() - k.cy) * d.z / k.fy, d.z);
  return d;
}

}  // namespace

std::vector<perception::PickingMethod> ParsePickingMethods(const std::string& text) {
  using perception::PickingMethod;
  if (text == "all")
    return {PickingMethod::kKmeansHarris, PickingMethod::kMidline, PickingMethod::kNormals};
  if (text == "both") return {PickingMethod::kKmeansHarris, PickingMethod::kMidline};
  if (text == "kmeans_harris") return {PickingMethod::kKmeansHarris};
  if (text == "midline") return {PickingMethod::kMidline};
  if (text == "normals") return {PickingMethod::kNormals};
  throw InputError(
      "--method", "--method", 0,
      "must be kmeans_harris, midline, normals, both (the first two) or all, got '" + text + "'");
}

namespace {

// The methods' configs with their pixel constants scaled to one camera's view of the cluster
// (`scale`: its picking.*_pixel_scale). The fruit split's constants are for the RGB-D camera's
// view (picking.rgbd_pixel_scale).
struct ScaledMethods {
  ScaledMethods(const perception::PickingConfig& c, double scale)
      : method(c.method.Scaled(scale)),
        split(c.fruit_split.Scaled(scale / c.rgbd_pixel_scale)),
        normals(c.normals.Scaled(scale)) {}
  const perception::KmeansHarrisConfig method;
  const perception::FruitSplitConfig split;
  const perception::NormalsConfig normals;
};

// PickingConfig::Validate (the scene loader) checks the constants unscaled; scaled to a camera's
// view they must stay in range too: InputError naming picking.pixel_scale otherwise.
void CheckScaledMethods(const bench::LitchiBenchConfig& config) {
  const perception::PickingConfig& c = config.picking;
  const std::pair<const char*, double> cameras[] = {{"stereo", c.stereo_pixel_scale},
                                                    {"RGB-D", c.rgbd_pixel_scale}};
  for (const auto& [camera, scale] : cameras) {
    const ScaledMethods m(c, scale);
    try {
      m.method.Validate();
      ValidatePrefixed("fruit_", m.split);
      ValidatePrefixed("normals_", m.normals);
    } catch (const ConfigError& e) {
      throw InputError(config.source_file, "picking.pixel_scale", 0,
                       std::string("the ") + camera + " camera's pixel scale " +
                           check::Number(scale) + " takes picking." + e.key() +
                           " out of range: " + e.message());
    }
  }
}

// The picking methods for one camera, their pixel constants scaled to its view of the cluster.
struct CameraPickers {
  CameraPickers(const perception::PickingConfig& c, double scale,
                const perception::OnnxSegmenter* segmenter)
      : scaled(c, scale),
        kmeans(scaled.method),
        midline(scaled.method, c.midline_height),
        normals(scaled.method, scaled.split, scaled.normals, segmenter) {}
  perception::ClusterSegmentation Segment(const ImageRgb8& rgb) const {
    return perception::SegmentCluster(rgb, scaled.method);
  }
  // `seg`: Segment(rgb), made once for all the methods.
  perception::PickingResult Find(perception::PickingMethod m, const ImageRgb8& rgb,
                                 const perception::ClusterSegmentation& seg) const {
    switch (m) {
      case perception::PickingMethod::kMidline:
        return midline.Find(seg);
      case perception::PickingMethod::kNormals:
        return normals.Find(rgb, seg);
      default:
        return kmeans.Find(rgb, seg);
    }
  }
  const ScaledMethods scaled;
  const perception::KmeansHarrisPicker kmeans;
  const perception::MidlinePicker midline;
  const perception::NormalsPicker normals;
};

// The picking stack under test, built once per job.
struct PickingStack {
  explicit PickingStack(const perception::PickingConfig& c)
      : config(c),
        segmenter(c.segmenter_kind == perception::SegmenterKind::kOnnx
                      ? std::make_unique<perception::OnnxSegmenter>(c.segmenter)
                      : nullptr),
        stereo(c, c.stereo_pixel_scale, segmenter.get()),
        rgbd(c, c.rgbd_pixel_scale, segmenter.get()),
        matcher(c.sgbm) {}
  // The calibration of the lab's procedure (null: the rig's nominal geometry).
  std::unique_ptr<perception::StereoRectifier> rectifier;
  const perception::PickingConfig& config;
  // The normals method's instance masks from a model (picking.segmenter), or null.
  const std::unique_ptr<const perception::OnnxSegmenter> segmenter;
  const CameraPickers stereo;  // on the stereo rig's left image
  const CameraPickers rgbd;    // on the RGB-D camera's image
  const perception::SgbmMatcher matcher;
};

// One settled cluster as the cameras saw it.
struct ClusterShot {
  sim::ClusterSpec spec;
  sim::SettleResult settle;
  sim::ClusterTruth truth;
  sim::StereoFrame stereo;
  sim::RgbdFrame rgbd;
  std::pair<ImageRgb8, ImageRgb8> rectified;  // with a calibration by procedure
  // Each camera's cluster segmentation, shared by the methods.
  perception::ClusterSegmentation left_segmentation, rgbd_segmentation;
};

ClusterShot Shoot(const bench::LitchiBenchConfig& config, std::uint64_t seed, sim::LitchiRig* rig) {
  ClusterShot s;
  sim::LitchiStage stage(config.world, seed);
  s.settle = stage.Settle().front();
  s.spec = stage.specs().front();
  s.truth = stage.truths().front();
  s.stereo = rig->RenderStereo(stage.Scene(), seed);
  s.rgbd = rig->RenderRgbd(stage.Scene(), seed);
  return s;
}

// Stereo: SGBM around the point, the disparity there, triangulation; scored against P'. With a
// calibration by procedure the pair is matched rectified by it, and the point triangulated with
// its Q; otherwise with the rig's nominal rectified geometry.
void ScoreStereo(const PickingStack& stack, const ClusterShot& shot,
                 const bench::PickingScoringConfig& scoring, const Eigen::Vector2d& point,
                 bench::PickingRecord* r) {
  const sim::StereoFrame& stereo = shot.stereo;
  const bool procedure = stack.rectifier != nullptr;
  const ImageRgb8& left = procedure ? shot.rectified.first : stereo.left;
  const ImageRgb8& right = procedure ? shot.rectified.second : stereo.right;
  const Eigen::Vector2d at = procedure ? stack.rectifier->ToRectified(point) : point;
  const int win = 48;
  const perception::DisparityMap map = stack.matcher.Match(
      left, right, static_cast<int>(at.x()) - win, static_cast<int>(at.y()) - win,
      static_cast<int>(at.x()) + win, static_cast<int>(at.y()) + win);
  const perception::DisparitySamplingConfig& ds = stack.config.disparity;
  const perception::DisparitySample d =
      perception::DisparityAt(map, at, ds.window, ds.min_fraction, ds.max_spread);
  if (!d.valid) return;
  const Eigen::Vector3d p =
      procedure ? Eigen::Vector3d(stereo.left_camera.X_WC *
                                  stack.rectifier->TriangulateLeft(at, d.disparity))
                : perception::Triangulate(stereo.left_camera, stereo.baseline, point, d.disparity);
  r->stereo_matched = true;
  r->pred_x = p.x();
  r->pred_y = p.y();
  r->pred_z = p.z();
  r->err_m = (p - shot.truth.picking_point_W).norm();
  r->within_r1 = r->err_m <= scoring.r1;
  r->within_r2 = r->err_m <= scoring.r2;
  r->cut = bench::FaultTolerantCut(p, shot.truth.picking_point_W, shot.truth.main_stem, scoring);
}

// One method on one cluster: the point on the left image (2D error), stereo (3D error) and the
// RGB-D path on the RGB-D camera's own image.
bench::PickingRecord ScoreMethod(const PickingStack& stack, const ClusterShot& shot,
                                 const bench::PickingScoringConfig& scoring,
                                 perception::PickingMethod m, bench::PickingRecord r,
                                 perception::PickingResult* left) {
  const sim::StereoFrame& stereo = shot.stereo;
  const sim::ClusterViewTruth& gt = stereo.left_truth;
  r.method = m;
  const perception::PickingResult res = stack.stereo.Find(m, stereo.left, shot.left_segmentation);
  *left = res;
  r.found = res.found;
  r.failure = res.failure;
  r.pred_type = res.type;
  const bool in_image = res.found && res.point.x() >= 0 && res.point.y() >= 0 &&
                        res.point.x() < stereo.left.width && res.point.y() < stereo.left.height;
  if (res.found) {
    r.pred_u = res.point.x();
    r.pred_v = res.point.y();
    r.err_px = (res.point - gt.picking_px).norm();
  }
  if (in_image) ScoreStereo(stack, shot, scoring, res.point, &r);
  const perception::PickingResult rr = stack.rgbd.Find(m, shot.rgbd.rgb, shot.rgbd_segmentation);
  if (rr.found) {
    Eigen::Vector3d p;
    const perception::StructureDepth d =
        RgbdPoint(shot.rgbd, rr, shot.rgbd_segmentation, stack.config, &p);
    r.rgbd_depth_source = d.source;
    if (d.valid) {
      r.rgbd_found = true;
      r.rgbd_err_m = (p - shot.truth.picking_point_W).norm();
    }
  }
  return r;
}

// The RGB-D fruit localisation on one cluster: the fruit region split into fruits, each located
// from its own depth, scored against the cluster's true fruits.
int LocateFruits(const PickingStack& stack, const ClusterShot& shot, int c,
                 std::vector<bench::FruitRecord>* out) {
  const sim::RgbdFrame& f = shot.rgbd;
  const perception::ClusterSegmentation& seg = shot.rgbd_segmentation;
  std::vector<perception::FruitInstance> found;
  if (seg.found) found = perception::RedFruits(f.rgb, seg.fruit_regions, stack.config.fruit_split);
  std::vector<bench::TrueFruit> truth;
  for (std::size_t t = 0; t < shot.truth.fruit_centres.size(); ++t) {
    bench::TrueFruit k{c, static_cast<int>(t), shot.truth.fruit_centres[t], 0.0};
    for (const sim::FruitView& v : f.truth.fruits)
      if (v.fruit == k.fruit) k.visible_fraction = v.visible_fraction;
    truth.push_back(k);
  }
  return bench::ScoreFruitInstances(f, found, truth, stack.config.fruit_radius_offset, out);
}

bench::PickingRecord ClusterRecord(const bench::LitchiBenchConfig& config, int c,
                                   std::uint64_t seed, const ClusterShot& shot) {
  const sim::ClusterViewTruth& gt = shot.stereo.left_truth;
  const bench::MidlineTruth mid = bench::MidlineTruthOf(gt, config);
  bench::PickingRecord base;
  base.cluster = c;
  base.seed = seed;
  base.fruits = static_cast<int>(shot.spec.fruits.size());
  base.settled = shot.settle.settled;
  base.settle_time_s = SimTimeToSeconds(shot.settle.time);
  base.true_u = gt.picking_px.x();
  base.true_v = gt.picking_px.y();
  base.true_x = shot.truth.picking_point_W.x();
  base.true_y = shot.truth.picking_point_W.y();
  base.true_z = shot.truth.picking_point_W.z();
  base.true_range_m =
      (shot.truth.picking_point_W - shot.stereo.left_camera.X_WC.translation()).norm();
  base.type = mid.type;
  base.deviation_deg = mid.deviation_deg;
  return base;
}

// One cluster's results: its rows (one per method) and its fruits.
struct ClusterResult {
  std::vector<bench::PickingRecord> rows;
  std::vector<bench::FruitRecord> fruits;
  int false_fruits = 0;
};

// Cluster c on this rig: settled, seen, picked and scored; its drawing to `image` when given.
ClusterResult RunCluster(const bench::LitchiBenchConfig& config, const PickingStack& stack,
                         const std::vector<perception::PickingMethod>& methods, int c,
                         sim::LitchiRig* rig, const std::string& image) {
  const std::uint64_t seed = StreamSeed(config.seed, kPickingStream, static_cast<std::uint64_t>(c));
  ClusterShot shot = Shoot(config, seed, rig);
  if (stack.rectifier)
    shot.rectified = stack.rectifier->Rectify(shot.stereo.left, shot.stereo.right);
  shot.left_segmentation = stack.stereo.Segment(shot.stereo.left);
  shot.rgbd_segmentation = stack.rgbd.Segment(shot.rgbd.rgb);
  ClusterResult r;
  const bench::PickingRecord base = ClusterRecord(config, c, seed, shot);
  r.false_fruits = LocateFruits(stack, shot, c, &r.fruits);
  // Each method's result on the left image, in its own slot of the drawing.
  std::map<perception::PickingMethod, perception::PickingResult> left;
  for (const perception::PickingMethod m : methods)
    r.rows.push_back(ScoreMethod(stack, shot, config.scoring, m, base, &left[m]));
  if (!image.empty()) {
    const auto slot = [&](perception::PickingMethod m) {
      const auto it = left.find(m);
      return it == left.end() ? nullptr : &it->second;
    };
    const PickingDrawing drawing{slot(perception::PickingMethod::kKmeansHarris),
                                 slot(perception::PickingMethod::kMidline),
                                 slot(perception::PickingMethod::kNormals)};
    io::WritePngRgb8(image, DrawPicking(shot.stereo.left, drawing, shot.stereo.left_truth));
  }
  return r;
}

std::string ImageName(int c) {
  char name[64];
  std::snprintf(name, sizeof(name), "images/cluster_%03d.png", c);
  return name;
}

// A worker's result file: every field, doubles exact (nlohmann writes the shortest round trip).
nlohmann::json ToJson(const ClusterResult& r) {
  nlohmann::json rows = nlohmann::json::array(), fruits = nlohmann::json::array();
  for (const bench::PickingRecord& k : r.rows) {
    rows.push_back({k.cluster,
                    k.seed,
                    k.fruits,
                    k.settled,
                    k.settle_time_s,
                    std::string(1, k.type),
                    k.deviation_deg,
                    static_cast<int>(k.method),
                    k.found,
                    k.failure,
                    k.pred_u,
                    k.pred_v,
                    k.true_u,
                    k.true_v,
                    k.err_px,
                    k.stereo_matched,
                    k.pred_x,
                    k.pred_y,
                    k.pred_z,
                    k.true_x,
                    k.true_y,
                    k.true_z,
                    k.err_m,
                    k.true_range_m,
                    k.within_r1,
                    k.within_r2,
                    k.cut,
                    k.rgbd_found,
                    k.rgbd_err_m,
                    static_cast<int>(k.rgbd_depth_source),
                    static_cast<int>(k.pred_type)});
  }
  for (const bench::FruitRecord& f : r.fruits) {
    fruits.push_back({f.view, f.cluster, f.fruit, f.true_x, f.true_y, f.true_z, f.true_range_m,
                      f.visible_fraction, f.located, f.pred_x, f.pred_y, f.pred_z, f.err_m});
  }
  return {{"rows", rows}, {"fruits", fruits}, {"false_fruits", r.false_fruits}};
}

ClusterResult FromJson(const nlohmann::json& j) {
  ClusterResult r;
  for (const nlohmann::json& a : j.at("rows")) {
    bench::PickingRecord k;
    int i = 0;
    k.cluster = a[i++];
    k.seed = a[i++];
    k.fruits = a[i++];
    k.settled = a[i++];
    k.settle_time_s = a[i++];
    k.type = a[i++].get<std::string>().at(0);
    k.deviation_deg = a[i++];
    k.method = static_cast<perception::PickingMethod>(a[i++].get<int>());
    k.found = a[i++];
    k.failure = a[i++];
    for (double* v : {&k.pred_u, &k.pred_v, &k.true_u, &k.true_v, &k.err_px}) *v = a[i++];
    k.stereo_matched = a[i++];
    for (double* v : {&k.pred_x, &k.pred_y, &k.pred_z, &k.true_x, &k.true_y, &k.true_z, &k.err_m,
                      &k.true_range_m})
      *v = a[i++];
    k.within_r1 = a[i++];
    k.within_r2 = a[i++];
    k.cut = a[i++];
    k.rgbd_found = a[i++];
    k.rgbd_err_m = a[i++];
    k.rgbd_depth_source = static_cast<perception::DepthSource>(a[i++].get<int>());
    k.pred_type = static_cast<char>(a[i++].get<int>());
    r.rows.push_back(k);
  }
  for (const nlohmann::json& a : j.at("fruits")) {
    bench::FruitRecord f;
    int i = 0;
    f.view = a[i++];
    f.cluster = a[i++];
    f.fruit = a[i++];
    for (double* v : {&f.true_x, &f.true_y, &f.true_z, &f.true_range_m, &f.visible_fraction})
      *v = a[i++];
    f.located = a[i++];
    for (double* v : {&f.pred_x, &f.pred_y, &f.pred_z, &f.err_m}) *v = a[i++];
    r.fruits.push_back(f);
  }
  r.false_fruits = j.at("false_fruits");
  return r;
}

// The calibration by procedure, computed in a worker of its own (no GL context in this process:
// llvmpipe's threads would not survive the fork of the cluster workers).
perception::StereoCalibration CalibrateInWorker(const bench::LitchiBenchConfig& config) {
  SharedBlock<perception::StereoCalibration> shared;
  SharedBlock<std::atomic<int>> ok;
  WorkerPoolOptions pool;
  pool.name = [](int) { return std::string("the stereo calibration"); };
  std::string failure;
  pool.on_failure = [&](int, const std::string& how) { failure = how; };
  RunWorkerPool(1, pool, [&](int) {
    sim::LitchiRig rig(config.rig, config.seed);
    *shared.get() = bench::CalibrateStereoRig(config, &rig);
    ok->store(1);
  });
  if (ok->load() != 1) throw std::runtime_error("the stereo calibration failed (" + failure + ")");
  return *shared.get();
}

// The clusters on `jobs` workers, each with its own rig kept from cluster to cluster; each
// cluster's result goes through a file in the staged folder, gathered in cluster order (the
// bytes do not depend on `jobs`).
std::vector<ClusterResult> RunClustersInWorkers(
    const bench::LitchiBenchConfig& config, const PickingJobOptions& o,
    const std::vector<perception::PickingMethod>& methods, const perception::StereoCalibration* k,
    int jobs, io::StagedOutputDir* out) {
  const std::filesystem::path work = out->Path(".work");
  std::filesystem::create_directories(work);
  std::unique_ptr<PickingStack> stack;  // each worker's own, made on first use
  std::unique_ptr<sim::LitchiRig> rig;
  SharedBlock<std::atomic<int>> done;
  FileTasks tasks;
  tasks.tasks = o.clusters;
  tasks.workers = jobs;
  tasks.noun = "cluster";
  tasks.file = [&work](int c) { return (work / (std::to_string(c) + ".json")).string(); };
  io::ProgressLine progress(o.progress);
  if (progress.enabled()) {
    tasks.on_tick = [&] {
      progress.Print("picking: %d/%d clusters, %.2f clusters/s", done->load(), o.clusters,
                     done->load() / std::max(progress.elapsed_s(), 1e-9));
    };
  }
  const std::string failure = RunFileTasks(tasks, [&](int c) {
    if (!stack) {
      stack = std::make_unique<PickingStack>(config.picking);
      if (k) stack->rectifier = std::make_unique<perception::StereoRectifier>(*k);
      rig = std::make_unique<sim::LitchiRig>(config.rig, config.seed);
    }
    const ClusterResult r =
        RunCluster(config, *stack, methods, c, rig.get(), o.images ? out->Path(ImageName(c)) : "");
    io::WriteFileAtomic(tasks.file(c), ToJson(r).dump());
    done->fetch_add(1);
  });
  progress.End();
  std::vector<ClusterResult> results;
  if (failure.empty()) {
    for (int c = 0; c < o.clusters; ++c) {
      results.push_back(FromJson(nlohmann::json::parse(io::ReadFile(tasks.file(c)))));
    }
  }
  std::filesystem::remove_all(work);
  if (!failure.empty()) throw std::runtime_error(failure + "; nothing was written to " + o.out_dir);
  return results;
}

}  // namespace

std::vector<bench::PickingRecord> RunPickingJob(const bench::LitchiBenchConfig& config,
                                                const PickingJobOptions& o, std::ostream& log,
                                                bench::FruitLocalisation* fruits_out) {
  if (o.clusters < 1 || o.clusters > 100000) {
    throw InputError("--clusters", "--clusters", 0,
                     "must be in [1, 100000], got " + std::to_string(o.clusters));
  }
  if (o.jobs < 0 || o.jobs > 256) {
    throw InputError("--jobs", "--jobs", 0,
                     "must be in [1, 256] (0: one per core), got " + std::to_string(o.jobs));
  }
  if (config.orchard.enabled) {
    throw InputError(config.source_file, "orchard", 0,
                     "silbench picking takes one cluster at a time in the lab (a scene without "
                     "an orchard: section); an orchard scene runs with silbench preposition");
  }
  const std::vector<perception::PickingMethod> methods = ParsePickingMethods(o.method);
  CheckScaledMethods(config);
  std::unique_ptr<io::StagedOutputDir> out;
  if (!o.out_dir.empty()) out = std::make_unique<io::StagedOutputDir>(o.out_dir);
  if (out && o.images) std::filesystem::create_directories(out->Path("images"));

  const int jobs = std::min(o.jobs == 0 ? AvailableCores() : o.jobs, o.clusters);
  const bool parallel = jobs > 1 && out;
  const bool procedure =
      config.picking.stereo_calibration == perception::StereoCalibrationSource::kProcedure;
  PickingStack stack(config.picking);
  std::unique_ptr<sim::LitchiRig> rig;
  if (!parallel) rig = std::make_unique<sim::LitchiRig>(config.rig, config.seed);
  const perception::StereoCalibration* calibration = nullptr;
  if (procedure) {
    stack.rectifier = std::make_unique<perception::StereoRectifier>(
        parallel ? CalibrateInWorker(config) : bench::CalibrateStereoRig(config, rig.get()));
    calibration = &stack.rectifier->calibration();
    log << "stereo calibration by procedure: board found in " << calibration->views_used << "/"
        << calibration->views << " view pairs, RMS " << calibration->rms_px << " px, baseline "
        << calibration->baseline_m() << " m\n";
  }
  std::vector<ClusterResult> results;
  if (parallel) {
    results = RunClustersInWorkers(config, o, methods, calibration, jobs, out.get());
  } else {
    io::ProgressLine progress(o.progress);
    for (int c = 0; c < o.clusters; ++c) {
      results.push_back(RunCluster(config, stack, methods, c, rig.get(),
                                   out && o.images ? out->Path(ImageName(c)) : ""));
      progress.Print("picking: %d/%d clusters, %.2f clusters/s", c + 1, o.clusters,
                     (c + 1) / std::max(progress.elapsed_s(), 1e-9));
    }
    progress.End();
  }
  std::vector<bench::PickingRecord> rows;
  bench::FruitLocalisation fruits;
  for (ClusterResult& r : results) {
    rows.insert(rows.end(), r.rows.begin(), r.rows.end());
    fruits.fruits.insert(fruits.fruits.end(), r.fruits.begin(), r.fruits.end());
    fruits.false_fruits += r.false_fruits;
    ++fruits.clusters;
  }
  if (out) {
    out->WriteText("clusters.csv", PickingCsv(rows));
    out->WriteText("fruits.csv", FruitCsv(fruits.fruits));
    out->WriteText("summary.json", PickingSummaryJson(config, rows, calibration, &fruits));
    out->Commit();
    log << "wrote " << o.out_dir << "/clusters.csv, fruits.csv, summary.json"
        << (o.images ? ", images/" : "") << "\n";
  }
  if (fruits_out) *fruits_out = std::move(fruits);
  return rows;
}

}  // namespace silbench::experiments
