// The RGB-D camera: metric depth, ground-truth boxes that match the rendered silhouettes,
// motion blur, noise, and byte-identical frames for the same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <set>
#include <string>
#include <vector>

#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/imager.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/tube_bench_rig.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

using silbench::testing::LoadBench;

// A scene with one tube in view at the first frame and no noise or blur.
silbench::bench::TubeBenchConfig CleanScene(std::vector<std::string> extra = {}) {
  std::vector<std::string> o = {"camera.depth.noise=false", "camera.imager.noise=false",
                                "camera.motion_blur=false", "targets.first_x=-1.4",
                                "belt.speed=0.5",           "camera.first_frame_time=3.0"};
  o.insert(o.end(), extra.begin(), extra.end());
  return LoadBench(o);
}

// Camera-frame z of the first intersection of the pixel's ray with an upright cylinder.
std::optional<double> RayCylinderZ(const CameraModel& cam, double u, double v,
                                   const Eigen::Vector3d& c_W, double r, double h) {
  const CameraIntrinsics& k = cam.intrinsics;
  const Eigen::Vector3d d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
  const Eigen::Vector3d o_W = cam.X_WC.translation();
  const Eigen::Vector3d d_W = cam.X_WC.linear() * d_C;  // z_C component is 1
  const double ox = o_W.x() - c_W.x(), oy = o_W.y() - c_W.y();
  const double a = d_W.x() * d_W.x() + d_W.y() * d_W.y();
  const double b = 2 * (ox * d_W.x() + oy * d_W.y());
  const double cc = ox * ox + oy * oy - r * r;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0) return std::nullopt;
  const double s = (-b - std::sqrt(disc)) / (2 * a);
  const double z = o_W.z() + s * d_W.z();
  if (std::abs(z - c_W.z()) > 0.5 * h) return std::nullopt;
  return s;  // d_C has unit z, so the parameter is the camera-frame depth
}

TEST(RgbdCameraTest, DepthAtTubeFrontEqualsTrueDistance) {
  for (const char* d : {"0.04", "0.10"}) {
    const silbench::bench::TubeBenchConfig c =
        CleanScene({std::string("targets.tube.diameter=") + d});
    TubeBenchRig rig(c.rig, c.seed);
    const RigFrame f = rig.NextFrame();
    ASSERT_FALSE(f.truth.objects.empty());
    const ObjectTruth& o = f.truth.objects.front();
    const auto uv = rig.camera().ProjectWorld(o.center_W);
    ASSERT_TRUE(uv.has_value());
    const int u = static_cast<int>(std::lround(uv->x()));
    const int v = static_cast<int>(std::lround(uv->y()));
    const auto z_true = RayCylinderZ(rig.camera(), u, v, o.center_W, 0.5 * o.diameter,
                                     c.rig.world.targets.tube.height);
    ASSERT_TRUE(z_true.has_value());
    EXPECT_EQ(f.truth.ids.at(u, v), o.id);
    EXPECT_NEAR(f.sensor.depth.at(u, v), *z_true, 0.002) << "diameter " << d;
  }
}

TEST(RgbdCameraTest, GroundTruthBoxMatchesRenderedSilhouette) {
  const silbench::bench::TubeBenchConfig c = CleanScene();
  TubeBenchRig rig(c.rig, c.seed);
  int checked = 0;
  for (int i = 0; i < 20; ++i) {
    const RigFrame f = rig.NextFrame();
    for (const ObjectTruth& o : f.truth.objects) {
      int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
      for (int y = 0; y < f.truth.ids.height; ++y)
        for (int x = 0; x < f.truth.ids.width; ++x)
          if (f.truth.ids.at(x, y) == o.id) {
            x0 = std::min(x0, x);
            y0 = std::min(y0, y);
            x1 = std::max(x1, x + 1);
            y1 = std::max(y1, y + 1);
          }
      ASSERT_GE(x1, 0) << "object " << o.id << " listed but not rendered";
      const double ix =
          std::max(0.0, std::min<double>(x1, o.bbox_px[2]) - std::max<double>(x0, o.bbox_px[0]));
      const double iy =
          std::max(0.0, std::min<double>(y1, o.bbox_px[3]) - std::max<double>(y0, o.bbox_px[1]));
      const double inter = ix * iy;
      const double uni = (x1 - x0) * (y1 - y0) +
                         (o.bbox_px[2] - o.bbox_px[0]) * (o.bbox_px[3] - o.bbox_px[1]) - inter;
      EXPECT_GE(inter / uni, 0.95) << "frame " << i << " object " << o.id;
      EXPECT_GT(o.visible_fraction, 0.0);
      EXPECT_LE(o.visible_fraction, 1.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(RgbdCameraTest, VisibleFractionIsOneForAnUnoccludedTubeInsideTheImage) {
  const silbench::bench::TubeBenchConfig c = CleanScene();
  TubeBenchRig rig(c.rig, c.seed);
  const RigFrame f = rig.NextFrame();
  ASSERT_FALSE(f.truth.objects.empty());
  const ObjectTruth& o = f.truth.objects.front();
  ASSERT_GT(o.bbox_px[0], 0.0);
  ASSERT_LT(o.bbox_px[2], c.rig.camera.width);
  EXPECT_NEAR(o.visible_fraction, 1.0, 0.03);
}

// Background pixels of a row (outside the tube's silhouette at t_capture) that carry some tube
// colour (over 10 % of the way from wall to tube on R - B: the tube is yellow, the wall grey).
int BlurredEdgePixels(const RigFrame& f, int row, int tube_x) {
  const ImageRgb8& im = f.sensor.rgb;
  auto rb = [&](int x) { return int(im.at(x, row, 0)) - int(im.at(x, row, 2)); };
  const double wall = rb(5);
  const double tube = rb(tube_x);
  int mixed = 0;
  for (int x = 0; x < im.width; ++x) {
    const double a = (rb(x) - wall) / (tube - wall);
    if (a > 0.1 && f.truth.ids.at(x, row) == 0) ++mixed;
  }
  return mixed;
}

// The first frame's tube: the row through its middle, its centre column and the blur length
// v * exposure * fx / z in pixels that the frame's exposure predicts.
struct TubeInFrame {
  int row = 0, x = 0;
  double blur_px = 0.0;
};
TubeInFrame TubeOf(const TubeBenchRig& rig, const RigFrame& f, double speed) {
  const ObjectTruth& o = f.truth.objects.at(0);
  const double z = (rig.camera().X_WC.inverse() * o.center_W).z();
  return {static_cast<int>(0.5 * (o.bbox_px[1] + o.bbox_px[3])),
          static_cast<int>(0.5 * (o.bbox_px[0] + o.bbox_px[2])),
          speed * f.sensor.exposure_s * rig.camera().intrinsics.fx / z};
}

// The blurred tube edge spreads over about v * exposure * fx / z pixels.
TEST(RgbdCameraTest, MotionBlurSmearsTheMovingEdge) {
  const std::vector<std::string> fixed = {"belt.speed=1.0", "camera.exposure_mode=shutter_priority",
                                          "camera.exposure_ms=16", "targets.count=1"};
  std::vector<std::string> blurred = fixed;
  blurred.insert(blurred.end(), {"camera.motion_blur=true", "camera.blur_subframes=16"});
  const silbench::bench::TubeBenchConfig sharp_scene = CleanScene(fixed);
  const silbench::bench::TubeBenchConfig blurred_scene = CleanScene(blurred);
  TubeBenchRig a(sharp_scene.rig, sharp_scene.seed);
  TubeBenchRig b(blurred_scene.rig, blurred_scene.seed);
  const RigFrame fa = a.NextFrame();
  const RigFrame fb = b.NextFrame();
  ASSERT_FALSE(fa.truth.objects.empty());
  EXPECT_DOUBLE_EQ(fb.sensor.exposure_s, 0.016);
  const TubeInFrame t = TubeOf(a, fb, 1.0);  // ~7 px per edge
  // Sharp: none. Blurred: the exposure is centred on t_capture, so each edge smears about
  // blur_px / 2 beyond the silhouette, blur_px in all.
  EXPECT_LE(BlurredEdgePixels(fa, t.row, t.x), 1);
  EXPECT_GE(BlurredEdgePixels(fb, t.row, t.x), static_cast<int>(0.6 * t.blur_px));
  EXPECT_LE(BlurredEdgePixels(fb, t.row, t.x), static_cast<int>(1.5 * t.blur_px + 2));
}

// The auto exposure holds the mean level at its target: ten times the light, a tenth of the
// exposure (and of the blur); too little light, the longest exposure and then gain.
TEST(ImagerTest, AutoExposureHoldsTheTargetAndSetsTheBlur) {
  struct Seen {
    double exposure_s, gain, mean, blur_px;
    int smear;
  };
  auto at = [](const char* lux) {
    const silbench::bench::TubeBenchConfig c =
        CleanScene({"belt.speed=1.0", "targets.count=1", "camera.motion_blur=true",
                    "camera.blur_subframes=32", std::string("lighting.illuminance_lux=") + lux});
    TubeBenchRig rig(c.rig, c.seed);
    RigFrame f = rig.NextFrame();
    for (int i = 0; i < 5; ++i) f = rig.NextFrame();
    EXPECT_FALSE(f.truth.objects.empty());
    const TubeInFrame t = TubeOf(rig, f, 1.0);
    return Seen{f.sensor.exposure_s, f.sensor.gain, render::MeanLevel(f.sensor.rgb), t.blur_px,
                BlurredEdgePixels(f, t.row, t.x)};
  };
  const Seen lab = at("500"), bright = at("5000"), dim = at("20");
  const double goal = 0.4 * 255;  // the scene's auto_exposure.target
  for (const Seen& s : {lab, bright}) {
    EXPECT_NEAR(s.mean, goal, 0.05 * goal);
    EXPECT_DOUBLE_EQ(s.gain, 1.0);
  }
  EXPECT_NEAR(lab.exposure_s / bright.exposure_s, 10.0, 0.05);
  EXPECT_GT(lab.exposure_s, 0.005);  // a lit lab: a long exposure (about 12 ms here)
  EXPECT_GE(lab.smear, static_cast<int>(0.6 * lab.blur_px));
  EXPECT_LE(bright.smear, static_cast<int>(1.5 * bright.blur_px + 2));
  EXPECT_LT(bright.smear, lab.smear / 3);
  // 20 lx: 25x the lab's scale; the AE's longest exposure (30 ms) gives 2.5x, the gain the rest.
  EXPECT_DOUBLE_EQ(dim.exposure_s, 0.030);
  EXPECT_GT(dim.gain, 3.0);
  EXPECT_NEAR(dim.mean, goal, 0.05 * goal);
}

// Shot + read noise: the spread of a static scene's pixels around their noise-free value is
// g * 255 / full_well * sqrt(e + read^2) at each level, so at the same brightness the dim
// scene's short-of-light exposure (high gain) is noisier.
TEST(ImagerTest, NoiseFollowsShotAndReadNoiseAtTheGain) {
  auto noise_std = [](const char* lux, double* predicted, double* gain) {
    const std::vector<std::string> o = {"targets.count=0", "belt.speed=0",
                                        std::string("lighting.illuminance_lux=") + lux};
    std::vector<std::string> noisy = o;
    noisy.push_back("camera.imager.noise=true");
    const silbench::bench::TubeBenchConfig c0 = CleanScene(o), c1 = CleanScene(noisy);
    TubeBenchRig clean(c0.rig, c0.seed), rig(c1.rig, c1.seed);
    const RigFrame a = clean.NextFrame(), b = rig.NextFrame();
    EXPECT_EQ(a.sensor.gain, b.sensor.gain);
    *gain = b.sensor.gain;
    const std::array<std::uint16_t, 256> sigma =
        render::NoiseSigmaQ8(c1.rig.camera.imager, *gain, 0.0);
    double sum2 = 0.0, expected2 = 0.0;
    for (std::size_t i = 0; i < a.sensor.rgb.data.size(); ++i) {
      const int v = a.sensor.rgb.data[i];
      if (v < 20 || v > 235) continue;  // clipping bounds the spread near the ends
      const double d = double(b.sensor.rgb.data[i]) - v;
      sum2 += d * d;
      const double s = sigma[v] / 256.0;
      expected2 += s * s + 1.0 / 12.0;  // + rounding to whole DN
    }
    *predicted = std::sqrt(expected2);
    return std::sqrt(sum2);
  };
  double lab_expected = 0, dim_expected = 0, lab_gain = 0, dim_gain = 0;
  const double lab = noise_std("500", &lab_expected, &lab_gain);
  const double dim = noise_std("20", &dim_expected, &dim_gain);
  EXPECT_NEAR(lab, lab_expected, 0.05 * lab_expected);
  EXPECT_NEAR(dim, dim_expected, 0.05 * dim_expected);
  EXPECT_GT(dim_gain, 5.0 * lab_gain);
  EXPECT_GT(dim, 1.8 * lab);
}

// The lens model is OpenCV's: projectPoints with the same coefficients gives the same pixel, and
// Undistort inverts Distort.
TEST(LensTest, ProjectionIsOpenCvsAndUndistortInvertsIt) {
  CameraModel cam;
  cam.intrinsics = IntrinsicsFromHfov(848, 480, 90.0);
  cam.intrinsics.distortion = {-0.0565, 0.0682, 0.00037, 0.00069, -0.0218};
  const CameraIntrinsics& k = cam.intrinsics;
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> dist(k.distortion.begin(), k.distortion.end());
  std::vector<cv::Point3d> points;
  for (double x : {-0.9, -0.3, 0.0, 0.4, 1.0})
    for (double y : {-0.5, 0.1, 0.55}) points.emplace_back(x, y, 1.3);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto uv = cam.ProjectCamera({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(uv->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(uv->y(), expected[i].y, 1e-9);
    const Eigen::Vector2d x_n(points[i].x / points[i].z, points[i].y / points[i].z);
    const Eigen::Vector2d back = Undistort(k.distortion, Distort(k.distortion, x_n));
    EXPECT_NEAR((back - x_n).norm(), 0.0, 1e-10);
  }
}

// Through a distorting lens a tube near the image side appears where OpenCV projects it (not
// where a pinhole would), and its truth box still matches its rendered silhouette.
TEST(LensTest, TubeNearTheSideAppearsWhereTheLensProjectsIt) {
  const silbench::bench::TubeBenchConfig c =
      CleanScene({"camera.distortion=[-0.2, 0.05, 0.001, -0.001, 0.0]", "targets.count=1",
                  "targets.first_x=-1.65"});
  ASSERT_TRUE(c.rig.camera.lens_distortion);
  TubeBenchRig rig(c.rig, c.seed);
  const RigFrame f = rig.NextFrame();
  ASSERT_EQ(f.truth.objects.size(), 1u);
  const ObjectTruth& o = f.truth.objects[0];
  const auto lens = rig.camera().ProjectWorld(o.center_W);
  CameraModel pinhole = rig.camera();
  pinhole.intrinsics.distortion = {};
  const auto ideal = pinhole.ProjectWorld(o.center_W);
  ASSERT_TRUE(lens && ideal);
  ASSERT_GT(std::abs(lens->x() - ideal->x()), 10.0) << "pick a tube further out";
  // The middle of the tube's pixels on the row through its centre.
  const int row = static_cast<int>(std::lround(lens->y()));
  int x0 = -1, x1 = -1;
  for (int x = 0; x < f.truth.ids.width; ++x) {
    if (f.truth.ids.at(x, row) != o.id) continue;
    if (x0 < 0) x0 = x;
    x1 = x;
  }
  ASSERT_GE(x0, 0);
  EXPECT_NEAR(0.5 * (x0 + x1), lens->x(), 1.5);
  // The truth box is the mask's box within a pixel on each side.
  int bx0 = 1 << 30, bx1 = -1, by0 = 1 << 30, by1 = -1;
  for (int y = 0; y < f.truth.ids.height; ++y)
    for (int x = 0; x < f.truth.ids.width; ++x)
      if (f.truth.ids.at(x, y) == o.id) {
        bx0 = std::min(bx0, x);
        bx1 = std::max(bx1, x + 1);
        by0 = std::min(by0, y);
        by1 = std::max(by1, y + 1);
      }
  EXPECT_NEAR(o.bbox_px[0], bx0, 1.0);
  EXPECT_NEAR(o.bbox_px[2], bx1, 1.0);
  EXPECT_NEAR(o.bbox_px[1], by0, 1.0);
  EXPECT_NEAR(o.bbox_px[3], by1, 1.0);
}

TEST(RgbdCameraTest, DepthNoiseFollowsTheRmsModel) {
  // A flat wall straight ahead: the spread of depth over a patch matches z^2 s / (f B).
  const silbench::bench::TubeBenchConfig c =
      LoadBench({"targets.count=0", "camera.look_at=[0, 0, 0.92]", "camera.depth.quantization=0"});
  TubeBenchRig rig(c.rig, c.seed);
  const RigFrame f = rig.NextFrame();
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 60; y < 120; ++y)
    for (int x = 300; x < 540; ++x) {
      const double z = f.sensor.depth.at(x, y);
      ASSERT_GT(z, 0.0);
      sum += z;
      sum2 += z * z;
      ++n;
    }
  const double mean = sum / n;
  const double std = std::sqrt(sum2 / n - mean * mean);
  const sim::render::DepthNoiseConfig& dn = c.rig.camera.depth;
  const double f_px = 0.5 * c.rig.camera.width / std::tan(0.5 * dn.hfov_deg * M_PI / 180.0);
  const double rms = mean * mean * dn.subpixel / (f_px * dn.baseline);
  // The wall is not exactly fronto-parallel over the patch; allow 15 %.
  EXPECT_NEAR(std, rms, 0.15 * rms);
}

bool SameFrame(const RigFrame& a, const RigFrame& b) {
  return a.sensor.rgb.data == b.sensor.rgb.data && a.sensor.depth.data == b.sensor.depth.data &&
         a.truth.ids.data == b.truth.ids.data && a.sensor.t_capture == b.sensor.t_capture;
}

TEST(RgbdCameraTest, SameSeedGivesIdenticalFramesDifferentSeedChangesNoise) {
  // Tube 1 in view from the first frame; no placement jitter, so only the noise depends on the
  // seed.
  silbench::bench::TubeBenchConfig c =
      LoadBench({"belt.speed=0.7", "targets.first_x=-0.9", "targets.spacing_jitter=0"});
  TubeBenchRig a(c.rig, c.seed);
  TubeBenchRig b(c.rig, c.seed);
  c.seed = 99;
  TubeBenchRig other(c.rig, c.seed);
  for (int i = 0; i < 4; ++i) {
    const RigFrame fa = a.NextFrame();
    const RigFrame fb = b.NextFrame();
    const RigFrame fo = other.NextFrame();
    EXPECT_TRUE(SameFrame(fa, fb)) << "frame " << i;
    EXPECT_TRUE(fa.sensor.depth.data != fo.sensor.depth.data) << "frame " << i;
    EXPECT_TRUE(fa.sensor.rgb.data != fo.sensor.rgb.data) << "frame " << i;
    EXPECT_TRUE(fa.truth.ids.data == fo.truth.ids.data) << "ground truth does not depend on noise";
    EXPECT_FALSE(fa.truth.objects.empty());
  }
}

// Frames that draw, read and warp again only the rows that changed are byte for byte the frames
// drawn whole: odd and even blur sub-frame counts, with and without the lens, with shadows, and an
// auto exposure that changes every frame (each change redraws the static layer: a whole frame),
// and a last tube leaving the view (the rows it left must be drawn again, though nothing moves
// there any more).
TEST(RgbdCameraTest, RowUpdatesGiveTheBytesOfWholeFrames) {
  const std::vector<std::vector<std::string>> cases = {
      {"belt.speed=0.7", "targets.count=1", "targets.first_x=0.15"},
      {"belt.speed=0.5"},
      {"belt.speed=0.3", "camera.blur_subframes=4"},
      {"belt.speed=0.7", "camera.lens_distortion=false", "lighting.shadows=true"},
      {"belt.speed=0.5", "camera.motion_blur=false", "camera.auto_exposure.tolerance=0"},
      {"belt.speed=0.7", "camera.auto_exposure.tolerance=0"}};
  for (const std::vector<std::string>& extra : cases) {
    std::vector<std::string> o = {"targets.first_x=-0.9", "targets.spacing=0.5"};
    o.insert(o.end(), extra.begin(), extra.end());  // a later first_x replaces the first
    const silbench::bench::TubeBenchConfig c = LoadBench(o);
    TubeBenchRig rows(c.rig, c.seed);
    TubeBenchRig whole(c.rig, c.seed);
    whole.DrawWholeFrames(true);
    std::string label;
    for (const std::string& e : extra) label += e + " ";
    int with_tube = 0;
    std::set<double> exposures;
    for (int i = 0; i < 14; ++i) {
      const RigFrame a = rows.NextFrame();
      const RigFrame b = whole.NextFrame();
      ASSERT_TRUE(SameFrame(a, b)) << label << "frame " << i;
      EXPECT_EQ(a.sensor.exposure_s, b.sensor.exposure_s);
      with_tube += !a.truth.objects.empty();
      exposures.insert(a.sensor.exposure_s);
    }
    const bool leaves = label.find("count=1") != std::string::npos;
    if (leaves) {
      EXPECT_GT(with_tube, 1) << label;
      EXPECT_LT(with_tube, 12) << label << "the tube should leave the view";
    } else {
      EXPECT_GE(with_tube, 10) << label;
    }
    if (label.find("tolerance=0") != std::string::npos) {
      EXPECT_GE(exposures.size(), 3u) << label << "the exposure should keep changing";
    }
  }
}

}  // namespace
}  // namespace silbench::sim
