// The litchi cluster: generated within its ranges, released under gravity it droops and settles,
// heavier fruit droops further, and the picking-point ground truth lies on the main stem.
#include "silbench/sim/physics/litchi_cluster.h"

#include <gtest/gtest.h>

#include <cmath>

namespace silbench::sim {
namespace {

ClusterWorldConfig Default() {
  ClusterWorldConfig c;
  c.Validate();
  return c;
}

constexpr std::uint64_t kWindSeed = 1;  // the scene's default seed

double DistanceToPolyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& line) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector3d ab = line[i + 1] - line[i];
    const double t = std::clamp((p - line[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (line[i] + t * ab - p).norm());
  }
  return best;
}

TEST(LitchiClusterTest, GeneratedWithinTheConfiguredRanges) {
  const ClusterWorldConfig c = Default();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ClusterSpec s = GenerateCluster(c.cluster, seed);
    EXPECT_GE(s.fruits.size(), 3u);
    EXPECT_LE(s.fruits.size(), 15u);
    EXPECT_EQ(s.main_segments, c.cluster.main_stem_segments);
    for (const FruitSpec& f : s.fruits) {
      EXPECT_GE(f.diameter, 0.030);
      EXPECT_LE(f.diameter, 0.040);
      EXPECT_GE(f.mass, 0.0214);
      EXPECT_LE(f.mass, 0.0318);
    }
    for (std::size_t a = 0; a < s.fruits.size(); ++a)
      for (std::size_t b = a + 1; b < s.fruits.size(); ++b)
        EXPECT_GT((s.fruits[a].centre_W - s.fruits[b].centre_W).norm(),
                  0.5 * (s.fruits[a].diameter + s.fruits[b].diameter))
            << "seed " << seed << " fruits " << a << ", " << b;
  }
  // Pure: the same seed gives the same cluster.
  EXPECT_EQ(GenerateCluster(c.cluster, 7).fruits[0].centre_W,
            GenerateCluster(c.cluster, 7).fruits[0].centre_W);
}

TEST(LitchiClusterTest, SettlesHangingBelowTheBranchAndDroops) {
  const ClusterWorldConfig c = Default();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const ClusterSpec spec = GenerateCluster(c.cluster, seed);
    ClusterWorld world(c, spec, kWindSeed);
    const ClusterTruth before = world.Truth();
    const SettleResult r = world.Settle();
    EXPECT_TRUE(r.settled) << "seed " << seed << " KE " << r.kinetic_energy;
    const ClusterTruth after = world.Truth();
    // Joints hold: the stem stays attached at the anchor.
    EXPECT_LT((after.main_stem.front() - spec.anchor_W).norm(), 2e-3) << "seed " << seed;
    for (std::size_t i = 0; i < after.fruit_centres.size(); ++i) {
      EXPECT_LT(after.fruit_centres[i].z(), spec.anchor_W.z()) << "seed " << seed;
    }
    // Gravity bent it down: the fork is lower than in the grown shape.
    EXPECT_LT(after.fork_W.z(), before.fork_W.z() - 2e-3) << "seed " << seed;
    std::printf("seed %llu: settled at %.2f s, fork dropped %.1f mm\n",
                static_cast<unsigned long long>(seed), SimTimeToSeconds(r.time),
                1e3 * (before.fork_W.z() - after.fork_W.z()));
  }
}

TEST(LitchiClusterTest, HeavierFruitDroopsFurther) {
  ClusterWorldConfig light = Default();
  light.cluster.fruit_mass = {0.0214, 0.0214};
  ClusterWorldConfig heavy = light;
  heavy.cluster.fruit_mass = {0.0318, 0.0318};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    // The same grown shape (masses do not change the geometry), different fruit mass.
    ClusterSpec spec_light = GenerateCluster(light.cluster, seed);
    ClusterSpec spec_heavy = GenerateCluster(heavy.cluster, seed);
    ASSERT_EQ(spec_light.fruits[0].centre_W, spec_heavy.fruits[0].centre_W);
    ClusterWorld a(light, spec_light, kWindSeed), b(heavy, spec_heavy, kWindSeed);
    ASSERT_TRUE(a.Settle().settled);
    ASSERT_TRUE(b.Settle().settled);
    EXPECT_LT(b.Truth().fork_W.z(), a.Truth().fork_W.z() - 1e-3) << "seed " << seed;
  }
}

TEST(LitchiClusterTest, PickingPointLiesOnTheMainStem) {
  const ClusterWorldConfig c = Default();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    ClusterWorld world(c, GenerateCluster(c.cluster, seed), kWindSeed);
    world.Settle();
    const ClusterTruth t = world.Truth();
    EXPECT_LT(DistanceToPolyline(t.picking_point_W, t.main_stem), 1e-9);
    // picking_offset along the stem from the fork (the stem is nearly straight near the fork).
    EXPECT_NEAR((t.picking_point_W - t.fork_W).norm(), c.cluster.picking_offset, 1e-3);
    EXPECT_GT(t.picking_point_W.z(), t.fork_W.z());
  }
  EXPECT_EQ(PointAboveFork({{0, 0, 1}, {0, 0, 0.5}, {0, 0, 0}}, 0.7), Eigen::Vector3d(0, 0, 0.7));
}

TEST(LitchiClusterTest, SameSeedSettlesIdentically) {
  const ClusterWorldConfig c = Default();
  ClusterWorld a(c, GenerateCluster(c.cluster, 5), kWindSeed),
      b(c, GenerateCluster(c.cluster, 5), kWindSeed);
  a.Settle();
  b.Settle();
  EXPECT_EQ(a.time(), b.time());
  const ClusterSnapshot sa = a.Snapshot(), sb = b.Snapshot();
  for (std::size_t i = 0; i < sa.fruits.size(); ++i)
    EXPECT_TRUE(sa.fruits[i].matrix() == sb.fruits[i].matrix());
}

// Fruits collide with each other and with the stems they do not hang from: neither in the grown
// shape nor once settled does a fruit's sphere reach into another or into a stem by more than
// the contact solver's slop under load (2 mm: the worst of these twelve is 1.7 mm, a heavy fruit
// resting on a 2.5 mm stalk). Before, half the generated clusters had a fruit through a stalk in
// the grown shape, and stalks swung through fruits.
TEST(LitchiClusterTest, FruitsAndStemsNeverInterpenetrate) {
  const ClusterWorldConfig c = Default();
  auto depth_into_segment = [](const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (a + t * ab - p).norm();
  };
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const ClusterSpec spec = GenerateCluster(c.cluster, seed);
    ClusterWorld w(c, spec, seed);
    for (int phase = 0; phase < 2; ++phase) {
      if (phase == 1) w.Settle();
      const ClusterSnapshot s = w.Snapshot();
      const double slop = phase == 0 ? 1e-6 : 2e-3;
      for (std::size_t f = 0; f < spec.fruits.size(); ++f) {
        const double rf = 0.5 * spec.fruits[f].diameter;
        const Eigen::Vector3d cf = s.fruits[f].translation();
        for (std::size_t g = f + 1; g < spec.fruits.size(); ++g) {
          const double gap =
              (s.fruits[g].translation() - cf).norm() - rf - 0.5 * spec.fruits[g].diameter;
          EXPECT_GT(gap, -slop) << "seed " << seed << " fruits " << f << ", " << g;
        }
        for (std::size_t k = 0; k < spec.segments.size(); ++k) {
          if (static_cast<int>(k) == spec.fruits[f].stalk_segment) continue;
          const double gap = depth_into_segment(cf, s.segments[k].first, s.segments[k].second) -
                             rf - 0.5 * spec.segments[k].diameter;
          EXPECT_GT(gap, -slop) << "seed " << seed << " fruit " << f << ", segment " << k;
        }
      }
    }
  }
}

// Clusters of 13-15 fruits (picking seeds 22, 29 and 89 of the default scene) whose fruit
// contacts pop for single steps long after the cluster stopped moving: with every step tested
// against the threshold they never settled within 12 s; the mean over hold_time settles them
// (3.9-4.4 s).
TEST(LitchiClusterTest, ClustersOfManyFruitsSettleDespiteContactPops) {
  const ClusterWorldConfig c = Default();
  for (const std::uint64_t seed :
       {17428049490014913009ull, 13385008609582180150ull, 17695264423913142940ull}) {
    const ClusterSpec spec = GenerateCluster(c.cluster, seed);
    EXPECT_GE(spec.fruits.size(), 13u) << seed;
    ClusterWorld w(c, spec, seed);
    const SettleResult r = w.Settle();
    EXPECT_TRUE(r.settled) << seed;
    EXPECT_LT(SimTimeToSeconds(r.time), 8.0) << seed;
  }
}

// The coarse solver while the cluster swings, the full one for the final hold: the cluster
// hangs where the full solver throughout puts it (P' within a few mm), settling sooner.
TEST(LitchiClusterTest, CoarseSolverWhileSwingingSettlesInTheFullSolversPose) {
  ClusterWorldConfig coarse = Default(), full = Default();
  ASSERT_GT(coarse.settle.coarse_iterations, 0);
  full.settle.coarse_iterations = 0;
  double sum = 0.0;
  const int n = 4;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    const ClusterSpec spec = GenerateCluster(coarse.cluster, seed);
    ClusterWorld a(coarse, spec, seed), b(full, spec, seed);
    ASSERT_TRUE(a.Settle().settled) << seed;
    ASSERT_TRUE(b.Settle().settled) << seed;
    const double d = (a.Truth().picking_point_W - b.Truth().picking_point_W).norm();
    EXPECT_LT(d, 0.003) << seed;
    sum += d;
  }
  EXPECT_LT(sum / n, 0.001);
  // With refine_energy at the settle threshold the switch comes only once the coarse solver
  // has settled it; the full solver's hold then settles it again.
  ClusterWorldConfig late = Default();
  late.settle.refine_energy = late.settle.kinetic_energy;
  late.Validate();
  ClusterWorld w(late, GenerateCluster(late.cluster, 1), 1);
  EXPECT_TRUE(w.Settle().settled);
}

TEST(LitchiClusterTest, SolverIterationsAreCheckedAgainstEachOther) {
  ClusterWorldConfig c = Default();
  c.settle.coarse_iterations = c.settle.solver_iterations + 1;
  EXPECT_THROW(c.Validate(), ConfigError);
  c = Default();
  c.settle.refine_energy = 0.5 * c.settle.kinetic_energy;
  EXPECT_THROW(c.Validate(), ConfigError);
}

}  // namespace
}  // namespace silbench::sim

#include "silbench/bench/loop/picking_truth.h"
#include "silbench/io/png_io.h"
#include "silbench/sim/litchi_rig.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

silbench::bench::LitchiBenchConfig WithAssets() {
  silbench::bench::LitchiBenchConfig c;
  c.rig.assets_dir = silbench::testing::SourceDir() + "/assets";
  return c;
}

TEST(LitchiRigTest, StereoAndRgbdViewsOfASettledCluster) {
  silbench::bench::LitchiBenchConfig c = WithAssets();
  // The rig's nominal, rectified geometry: ideal stereo cameras (the physical ones' lenses and
  // tolerances: tests/sim/litchi_cameras_test.cc).
  c.rig.stereo.camera.imaging = render::Imaging::kIdeal;
  const ClusterSpec spec = GenerateCluster(c.world.cluster, 3);
  ClusterWorld world(c.world, spec, c.seed);
  ASSERT_TRUE(world.Settle().settled);
  LitchiRig rig(c.rig, c.seed);
  const StereoFrame s = rig.RenderStereo(spec, world.Snapshot(), world.Truth(), 1);
  const ClusterViewTruth& t = s.left_truth;
  ASSERT_TRUE(t.cluster_visible);
  ASSERT_TRUE(t.picking_in_image);
  // P' hangs above the fruits: above the box's lower half, and the box holds every fruit centre.
  EXPECT_LT(t.picking_px.y(), 0.5 * (t.box_px[1] + t.box_px[3]));
  for (const FruitView& f : t.fruits) {
    if (f.visible_fraction < 0.2) continue;
    EXPECT_GE(f.centre_px.x(), t.box_px[0]);
    EXPECT_LE(f.centre_px.x(), t.box_px[2]);
  }
  // Ground-truth disparity is f B / Z of the true depth, about 400 px at 1 m.
  const int cx = static_cast<int>(t.picking_px.x()), cy = static_cast<int>(t.picking_px.y());
  const float z = t.depth.at(cx, cy);
  ASSERT_GT(z, 0.5f);
  EXPECT_NEAR(s.disparity.at(cx, cy), c.rig.stereo.fx * c.rig.stereo.baseline / z, 1e-3);
  EXPECT_NEAR(z, t.picking_depth, 0.01);  // the stem is drawn at P'
  // The right view sees the cluster shifted left by about the disparity (f B / Z ~ 400 px).
  EXPECT_FALSE(s.left.data == s.right.data);
  ASSERT_TRUE(s.right_truth.cluster_visible);
  EXPECT_NEAR(t.box_px[0] - s.right_truth.box_px[0], c.rig.stereo.fx * c.rig.stereo.baseline / z,
              40.0);
  EXPECT_NEAR(t.box_px[1], s.right_truth.box_px[1], 1.0);  // rectified: same rows
  // The mid-line point is above the box on its mid-line; the type follows P''s offset from it.
  const silbench::bench::MidlineTruth m = silbench::bench::MidlineTruthOf(t, c);
  EXPECT_NEAR(m.midline_px.x(), 0.5 * (t.box_px[0] + t.box_px[2]), 1e-9);
  EXPECT_LT(m.midline_px.y(), t.box_px[1]);
  EXPECT_EQ(m.type, std::abs(t.picking_px.x() - m.midline_px.x()) >
                            c.scoring.type_b_offset * (t.box_px[2] - t.box_px[0])
                        ? 'B'
                        : 'A');

  const RgbdFrame d = rig.RenderRgbd(spec, world.Snapshot(), world.Truth(), 1);
  ASSERT_TRUE(d.truth.cluster_visible);
  int valid = 0;
  for (float v : d.depth.data) valid += v > 0.0f;
  EXPECT_GT(valid, d.depth.data.size() / 2);
  const std::string out = silbench::testing::ScratchDir("litchi_rig");
  io::WritePngRgb8(out + "/left.png", s.left);
  io::WritePngRgb8(out + "/right.png", s.right);
  io::WritePngRgb8(out + "/rgbd.png", d.rgb);
}

}  // namespace
}  // namespace silbench::sim

#include "silbench/bench/scene/scene_loader.h"

namespace silbench::experiments {
namespace {

using sim::ClusterSpec;
using sim::ClusterWorld;
using sim::GenerateCluster;
using sim::SettleResult;

// scenes/litchi_bench.yaml says its values are the defaults: it must load to the default config.
TEST(LitchiSceneTest, SceneFileHoldsTheDefaults) {
  const bench::LitchiBenchConfig f =
      bench::LoadLitchiScene(silbench::testing::SourceDir() + "/scenes/litchi_bench.yaml");
  const bench::LitchiBenchConfig d;
  EXPECT_EQ(f.world.cluster.anchor, d.world.cluster.anchor);
  EXPECT_EQ(f.world.cluster.fruit_mass.min, d.world.cluster.fruit_mass.min);
  EXPECT_EQ(f.world.cluster.stalk_length.max, d.world.cluster.stalk_length.max);
  EXPECT_EQ(f.world.cluster.joint_stiffness, d.world.cluster.joint_stiffness);
  EXPECT_EQ(f.world.cluster.picking_offset, d.world.cluster.picking_offset);
  EXPECT_EQ(f.world.cluster.stem_color, d.world.cluster.stem_color);
  EXPECT_EQ(f.world.settle.kinetic_energy, d.world.settle.kinetic_energy);
  EXPECT_EQ(f.rig.stereo.position, d.rig.stereo.position);
  EXPECT_EQ(f.rig.stereo.fx, d.rig.stereo.fx);
  EXPECT_EQ(f.rig.rgbd.depth.min_range, d.rig.rgbd.depth.min_range);
  // The cameras' error sources, each camera's own defaults.
  for (const auto& [file, def] : {std::pair{&f.rig.stereo.camera, &d.rig.stereo.camera},
                                  std::pair{&f.rig.rgbd.camera, &d.rig.rgbd.camera}}) {
    EXPECT_EQ(file->imaging, def->imaging);
    EXPECT_EQ(file->exposure_mode, def->exposure_mode);
    EXPECT_EQ(file->auto_exposure.max_ms, def->auto_exposure.max_ms);
    EXPECT_EQ(file->imager.pixel_um, def->imager.pixel_um);
    EXPECT_EQ(file->imager.full_well_e, def->imager.full_well_e);
    EXPECT_EQ(file->imager.read_noise_e, def->imager.read_noise_e);
    EXPECT_EQ(file->imager.f_number, def->imager.f_number);
    EXPECT_EQ(file->psf_sigma_px, def->psf_sigma_px);
    EXPECT_EQ(file->distortion, def->distortion);
    EXPECT_EQ(file->reports_distortion, def->reports_distortion);
    EXPECT_EQ(file->rgb_noise_std, def->rgb_noise_std);
    EXPECT_EQ(file->bayer, def->bayer);
  }
  EXPECT_EQ(f.rig.stereo.tolerances.principal_point_px, d.rig.stereo.tolerances.principal_point_px);
  EXPECT_EQ(f.rig.stereo.tolerances.translation_m, d.rig.stereo.tolerances.translation_m);
  EXPECT_EQ(f.rig.stereo.calibration.flatness_m, d.rig.stereo.calibration.flatness_m);
  EXPECT_EQ(f.rig.stereo.calibration.print_scale, d.rig.stereo.calibration.print_scale);
  EXPECT_EQ(f.rig.rgbd.depth.model, d.rig.rgbd.depth.model);
  EXPECT_EQ(f.rig.rgbd.depth.window_px, d.rig.rgbd.depth.window_px);
  EXPECT_EQ(f.rig.rgbd.depth.flying_fraction, d.rig.rgbd.depth.flying_fraction);
  EXPECT_EQ(f.rig.rgbd.depth.saturated_level, d.rig.rgbd.depth.saturated_level);
  EXPECT_EQ(f.picking.method.roi_height, d.picking.method.roi_height);
  EXPECT_EQ(f.picking.method.circle_radius, d.picking.method.circle_radius);
  EXPECT_EQ(f.picking.sgbm.p2, d.picking.sgbm.p2);
  EXPECT_EQ(f.scoring.r2, d.scoring.r2);
  // Overrides reach the config, and a tube scene is told apart.
  bench::SceneLoadOptions o;
  o.overrides = {"picking.r2=0.03", "cluster.fruits_max=9"};
  const bench::LitchiBenchConfig g =
      bench::LoadLitchiScene(silbench::testing::SourceDir() + "/scenes/litchi_bench.yaml", o);
  EXPECT_EQ(g.scoring.r2, 0.03);
  EXPECT_EQ(g.world.cluster.fruits_max, 9);
  EXPECT_EQ(bench::SceneBench(silbench::testing::SourceDir() + "/scenes/litchi_bench.yaml"),
            bench::Bench::kLitchi);
  EXPECT_EQ(bench::SceneBench(silbench::testing::SourceDir() + "/scenes/tube_bench.yaml"),
            bench::Bench::kTube);
}

// Wind gusts move the cluster; once they stop it still settles.
TEST(LitchiClusterTest, WindSwingsItAndItSettlesAfter) {
  bench::LitchiBenchConfig calm;
  bench::LitchiBenchConfig windy = calm;
  windy.world.settle.wind_force = 0.02;  // N per fruit
  windy.world.settle.wind_until = 1.5;
  const ClusterSpec spec = GenerateCluster(calm.world.cluster, 2);
  ClusterWorld a(calm.world, spec, calm.seed), b(windy.world, spec, windy.seed);
  a.StepTo(SecondsToSimTime(1.4));
  b.StepTo(SecondsToSimTime(1.4));
  EXPECT_GT((b.Truth().fruit_centres[0] - a.Truth().fruit_centres[0]).norm(), 2e-3);
  const SettleResult r = b.Settle();
  EXPECT_TRUE(r.settled);
  EXPECT_GT(SimTimeToSeconds(r.time), 1.5);
}

}  // namespace
}  // namespace silbench::experiments
