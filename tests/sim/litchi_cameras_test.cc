// The litchi rigs' cameras with their error sources (physical imaging, docs/error_sources.md):
// the imager's noise follows shot and read noise at the exposure and gain, a point near the
// image's corner appears where the lens (as built) projects it, not where a pinhole would.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/core/statistics.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "silbench/sim/render/imager.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

struct Settled {
  bench::LitchiBenchConfig config;
  ClusterSpec spec;
  ClusterSnapshot pose;
  ClusterTruth truth;
};

Settled SettledCluster() {
  Settled s;
  s.config.rig.assets_dir = silbench::testing::SourceDir() + "/assets";
  s.spec = GenerateCluster(s.config.world.cluster, 3);
  ClusterWorld world(s.config.world, s.spec, s.config.seed);
  world.Settle();
  s.pose = world.Snapshot();
  s.truth = world.Truth();
  return s;
}

// Mean and standard deviation of channel `c` over a square of the backdrop (bottom left, away
// from the cluster).
void PatchStats(const ImageRgb8& img, int c, double* mean, double* std_dev) {
  std::vector<double> v;
  for (int y = 1000; y < 1100; ++y)
    for (int x = 50; x < 150; ++x) v.push_back(img.data[img.Index(x, y) + c]);
  *mean = Mean(v);
  *std_dev = Std(v);
}

TEST(LitchiCamerasTest, ImagerNoiseFollowsShotAndReadNoiseAtTheExposureAndGain) {
  Settled s = SettledCluster();
  render::ColourCameraConfig& cam = s.config.rig.stereo.camera;
  cam.exposure_mode = render::ExposureMode::kManual;
  cam.psf_sigma_px = 0.0;  // independent pixels, so the patch's spread is the noise
  cam.bayer = false;
  cam.lens_distortion = false;
  double std_at[2] = {0, 0}, mean_at[2] = {0, 0};
  const double gains[2] = {1.0, 4.0};
  for (int i = 0; i < 2; ++i) {
    cam.gain = gains[i];
    cam.exposure_ms = 8.0 / gains[i];  // one brightness, four times the gain
    LitchiRig rig(s.config.rig, s.config.seed);
    const StereoFrame f = rig.RenderStereo(s.spec, s.pose, s.truth, 1);
    EXPECT_EQ(f.gain, gains[i]);
    EXPECT_NEAR(f.exposure_s, cam.exposure_ms * 1e-3, 1e-12);
    PatchStats(f.left, 1, &mean_at[i], &std_at[i]);
    const std::array<std::uint16_t, 256> sigma =
        render::NoiseSigmaQ8(cam.imager, gains[i], cam.rgb_noise_std);
    const double expected = sigma[static_cast<std::size_t>(std::lround(mean_at[i]))] / 256.0;
    std::printf("gain %.0f: level %.1f DN, noise %.3f DN (model %.3f DN)\n", gains[i], mean_at[i],
                std_at[i], expected);
    // 10 000 samples: the std is within 2 % of its value; 10 % allows for the level's rounding.
    EXPECT_NEAR(std_at[i], expected, 0.1 * expected);
  }
  EXPECT_NEAR(mean_at[1], mean_at[0], 0.02 * mean_at[0]) << "the same brightness";
  EXPECT_GT(std_at[1], 1.6 * std_at[0]) << "four times the gain: about twice the shot noise";
  // A longer exposure at unity gain: brighter and, relative to the level, less noisy.
  cam.gain = 1.0;
  cam.exposure_ms = 16.0;
  LitchiRig rig(s.config.rig, s.config.seed);
  double mean_long = 0, std_long = 0;
  PatchStats(rig.RenderStereo(s.spec, s.pose, s.truth, 1).left, 1, &mean_long, &std_long);
  EXPECT_NEAR(mean_long, 2.0 * mean_at[0], 0.05 * mean_at[0]);
  EXPECT_LT(std_long / mean_long, std_at[0] / mean_at[0]);
}

// The silhouette centroid of instance `id` in an id image.
Eigen::Vector2d Centroid(const IdImage& ids, std::uint16_t id, int* count) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  *count = 0;
  for (int y = 0; y < ids.height; ++y)
    for (int x = 0; x < ids.width; ++x)
      if (ids.at(x, y) == id) {
        sum += Eigen::Vector2d(x, y);
        ++*count;
      }
  return *count ? Eigen::Vector2d(sum / *count) : sum;
}

TEST(LitchiCamerasTest, APointNearTheCornerAppearsWhereTheLensProjectsIt) {
  Settled s = SettledCluster();
  render::ColourCameraConfig& cam = s.config.rig.stereo.camera;
  cam.distortion = {-0.2, 0.0, 0.0, 0.0, 0.0};  // strong barrel: about 11 px at the marker
  // A thin square marker 1 m in front of the left camera, near its image's lower right corner.
  const Eigen::Vector3d& c = s.config.rig.stereo.position;
  const Eigen::Vector3d p_W = c + Eigen::Vector3d(0.9 * 800 / 3636.0, 1.0, -0.9 * 600 / 3636.0);
  PropConfig marker;
  marker.position = p_W;
  marker.size = Eigen::Vector3d(0.02, 0.001, 0.02);
  s.config.rig.props = {marker};
  LitchiRig rig(s.config.rig, s.config.seed);
  const StereoFrame f = rig.RenderStereo(s.spec, s.pose, s.truth, 1);
  int count = 0;
  const Eigen::Vector2d seen = Centroid(f.left_truth.ids, kPropInstanceId, &count);
  ASSERT_GT(count, 2000) << "a 73 px square";
  const CameraModel lens = rig.LeftCameraAsBuilt();
  CameraModel pinhole = lens;
  pinhole.intrinsics.distortion = {};
  // The marker's face is 0.5 mm nearer than its centre: 0.2 px; the silhouette's centroid is
  // within 0.5 px of the projected centre.
  const Eigen::Vector2d through_lens = *lens.ProjectWorld(p_W);
  const Eigen::Vector2d through_pinhole = *pinhole.ProjectWorld(p_W);
  std::printf("marker at (%.2f, %.2f) px: lens (%.2f, %.2f), pinhole (%.2f, %.2f)\n", seen.x(),
              seen.y(), through_lens.x(), through_lens.y(), through_pinhole.x(),
              through_pinhole.y());
  EXPECT_LT((seen - through_lens).norm(), 0.5);
  EXPECT_GT((seen - through_pinhole).norm(), 8.0);
  // The nominal calibration knows neither the distortion nor the tolerances: it projects the
  // marker elsewhere again.
  EXPECT_GT((seen - *rig.LeftCamera().ProjectWorld(p_W)).norm(), 3.0);
}

// A left view alone (a dataset of the left camera) is the pair's left view, byte for byte, with
// nothing drawn for the right camera; a second rig of the same seed (whose lens warps come from
// the process's cache) draws the same.
TEST(LitchiCamerasTest, TheLeftViewAloneIsThePairsLeftView) {
  Settled s = SettledCluster();
  LitchiRig rig(s.config.rig, s.config.seed);
  const LitchiScene scene{{{&s.spec, &s.pose, &s.truth}}};
  const StereoFrame both = rig.RenderStereo(scene, 5);
  LitchiRig again(s.config.rig, s.config.seed);
  const StereoFrame left = again.RenderStereo(scene, 5, /*right=*/false);
  EXPECT_EQ(left.left.data, both.left.data);
  EXPECT_EQ(left.left_truth.ids.data, both.left_truth.ids.data);
  EXPECT_EQ(left.exposure_s, both.exposure_s);
  EXPECT_TRUE(left.right.empty());
  EXPECT_TRUE(left.right_clusters.empty());
  ASSERT_FALSE(both.right.empty());
  EXPECT_NE(both.right.data, both.left.data);
}

// The D435's rolling shutter: a vertical rod seen from a camera driving past leans, its lower
// rows (exposed later) displaced against the motion by v t f / z; at rest it stands straight.
TEST(LitchiCamerasTest, ARollingShutterLeansAVerticalRodWhenTheCameraMoves) {
  Settled s = SettledCluster();
  const LitchiRgbdConfig& r = s.config.rig.rgbd;
  PropConfig rod;
  rod.position = r.position + Eigen::Vector3d(0.1, 0.9, 0.0);
  rod.size = Eigen::Vector3d(0.004, 0.004, 0.5);
  s.config.rig.props = {rod};
  LitchiRig rig(s.config.rig, s.config.seed);
  // The rod's x centre in the rows `y0`..`y0 + 20` of an id image.
  const auto x_at = [](const IdImage& ids, int y0) {
    double sum = 0;
    int n = 0;
    for (int y = y0; y < y0 + 20; ++y)
      for (int x = 0; x < ids.width; ++x)
        if (ids.at(x, y) == kPropInstanceId) {
          sum += x;
          ++n;
        }
    return n ? sum / n : -1.0;
  };
  const RgbdFrame still = rig.RenderRgbd(s.spec, s.pose, s.truth, 1);
  const double v = 0.5;  // m/s, a fast drive to make the lean plain
  rig.SetRgbdVelocity({v, 0.0, 0.0});
  const RgbdFrame moving = rig.RenderRgbd(s.spec, s.pose, s.truth, 1);
  const int top = 160, bottom = 540;  // rows inside the rod's 0.5 m (about 500 px)
  const double lean_still = x_at(still.truth.ids, bottom) - x_at(still.truth.ids, top);
  const double lean = x_at(moving.truth.ids, bottom) - x_at(moving.truth.ids, top);
  // Rows 380 apart are exposed 25 ms * 380 / 720 later: the camera has moved 6.6 mm, the rod
  // 0.9 m away shifts by -f * 6.6 mm / 0.9 m.
  const double fx = rig.RgbdCamera().intrinsics.fx;
  const double expected = -v * 0.025 * (bottom - top) / 720.0 * fx / 0.9;
  std::printf("rod lean: %.2f px at rest, %.2f px moving (expected %.2f)\n", lean_still, lean,
              expected);
  EXPECT_LT(std::abs(lean_still), 0.5);
  EXPECT_NEAR(lean, expected, 0.25 * std::abs(expected) + 0.5);
}

// A video's auto exposure: the first frame meters itself as a still does (the same bytes), the
// next ones take the setting the loop left, which holds while the scene's level stays within
// the tolerance.
TEST(LitchiCamerasTest, AVideosExposureFollowsFromFrameToFrame) {
  Settled s = SettledCluster();
  LitchiRig rig(s.config.rig, s.config.seed);
  const RgbdFrame still = rig.RenderRgbd(s.spec, s.pose, s.truth, 1);
  rig.SetRgbdVideo(true);
  const RgbdFrame first = rig.RenderRgbd(s.spec, s.pose, s.truth, 1);
  const RgbdFrame second = rig.RenderRgbd(s.spec, s.pose, s.truth, 2);
  EXPECT_EQ(first.rgb.data, still.rgb.data);
  EXPECT_EQ(second.exposure_s, first.exposure_s);
  EXPECT_EQ(second.gain, first.gain);
  EXPECT_GT(first.exposure_s, 0.0);
}

// Without the sensor's depth (a consumer of the colour alone, fruit-track) the view leaves its
// depth empty and is otherwise the same: colour, truths and their depth, byte for byte.
TEST(LitchiCamerasTest, AViewWithoutTheSensorsDepthIsTheSameColourAndTruth) {
  Settled s = SettledCluster();
  LitchiRig rig(s.config.rig, s.config.seed);
  rig.SetRgbdVelocity({0.15, 0.0, 0.0});  // rolling shutter bands too
  const RgbdFrame with = rig.RenderRgbd(s.spec, s.pose, s.truth, 4);
  rig.SetRgbdSensorDepth(false);
  const RgbdFrame without = rig.RenderRgbd(s.spec, s.pose, s.truth, 4);
  ASSERT_FALSE(with.depth.empty());
  EXPECT_TRUE(without.depth.empty());
  EXPECT_EQ(without.rgb.data, with.rgb.data);
  EXPECT_EQ(without.truth.ids.data, with.truth.ids.data);
  EXPECT_EQ(without.truth.depth.data, with.truth.depth.data);
  ASSERT_EQ(without.clusters.size(), with.clusters.size());
  EXPECT_EQ(without.clusters.front().fruits.size(), with.clusters.front().fruits.size());
  EXPECT_NE(with.depth.data, with.truth.depth.data);  // the sensor's depth has its errors
  rig.SetRgbdSensorDepth(true);
  EXPECT_EQ(rig.RenderRgbd(s.spec, s.pose, s.truth, 4).depth.data, with.depth.data);
}

}  // namespace
}  // namespace silbench::sim
