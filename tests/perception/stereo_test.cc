// SGBM on a rendered textured plane with the stereo rig's geometry (papers 002/003: 1600x1200,
// fx 3636 px, baseline 110 mm) recovers its depth within what that geometry predicts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "perception/refused_as_bug.h"
#include "silbench/perception/stereo/sgbm_matcher.h"
#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/renderer.h"
#include "test_util.h"

namespace silbench {
namespace {

using perception::DisparityMap;
using perception::SgbmConfig;
using perception::SgbmMatcher;

constexpr int kW = 1600, kH = 1200;
constexpr double kF = 3636.0, kB = 0.110;

CameraModel Camera(double x) {
  CameraModel c;
  c.intrinsics = {kW, kH, kF, kF, 0.5 * (kW - 1), 0.5 * (kH - 1), {}};
  c.X_WC = LookAt(Eigen::Vector3d(x, 0, 1), Eigen::Vector3d(x, 1, 1), Eigen::Vector3d::UnitZ());
  return c;
}

struct PlaneResult {
  double median_z = 0.0;
  double p90_abs_error = 0.0;
  double valid_fraction = 0.0;
};

// A fronto-parallel textured plane at distance z, matched in a 400x300 window at the centre.
PlaneResult MatchPlane(double z, const SgbmConfig& config) {
  sim::render::Renderer r(kW, kH);
  const int belt =
      r.AddAsset(sim::render::LoadGltfAsset(silbench::testing::SourceDir() + "/assets/belt.gltf"));
  sim::render::DrawItem plane;
  plane.asset = belt;
  const double size = 2.0 * z;  // fills the view
  plane.X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(size, 0.01, size).asDiagonal();
  plane.X_WA.block<3, 1>(0, 3) = Eigen::Vector3d(0, z + 0.005, 1);
  // About 10 texture tiles across the plane: one tile (64 texels) spans ~700 px at any distance,
  // far more than the disparity range searched, so the tiling cannot alias.
  plane.uv_scale =
      Eigen::Vector2f(static_cast<float>(size / (0.19 * z)), static_cast<float>(size / (0.19 * z)));
  plane.color = Eigen::Vector3f(0.8f, 0.75f, 0.7f);
  sim::render::Lighting light;
  light.sun_direction_W = Eigen::Vector3f(0.2f, 1.0f, -0.3f);
  sim::render::RenderOutput left, right;
  r.Render(Camera(0.0), 0.05, 20.0, {plane}, light, {}, &left);
  r.Render(Camera(kB), 0.05, 20.0, {plane}, light, {true, false, false, {}}, &right);
  const SgbmMatcher matcher(config);
  const DisparityMap map = matcher.Match(left.rgb, right.rgb, 600, 450, 1000, 750);
  std::vector<double> zs, errs;
  for (float d : map.disparity.data) {
    if (d <= 0.0f) continue;
    const double zz = kF * kB / d;
    zs.push_back(zz);
    errs.push_back(std::abs(zz - z));
  }
  PlaneResult res;
  res.valid_fraction = static_cast<double>(zs.size()) / map.disparity.data.size();
  if (zs.empty()) return res;
  std::sort(zs.begin(), zs.end());
  std::sort(errs.begin(), errs.end());
  res.median_z = zs[zs.size() / 2];
  res.p90_abs_error = errs[errs.size() * 9 / 10];
  return res;
}

// Depth error from disparity error: dZ = Z^2 dd / (f B). With a sub-pixel disparity error of
// 0.5 px (OpenCV's SGBM reports 1/16 px steps; 0.5 px allows for interpolation bias on a smooth
// texture) that is 1.2 mm at 1 m and 11 mm at 3 m for the bias (median), and twice that for 90 %
// of the pixels.
double Bound(double z, double dd) { return z * z * dd / (kF * kB); }

// Matches a plane at `z` searching disparities [min_d, min_d + num_d) and checks the bounds.
void ExpectPlaneRecovered(double z, int min_d, int num_d) {
  SgbmConfig c;
  c.min_disparity = min_d;
  c.num_disparities = num_d;
  const PlaneResult r = MatchPlane(z, c);
  EXPECT_GT(r.valid_fraction, 0.9);
  EXPECT_NEAR(r.median_z, z, Bound(z, 0.5));
  EXPECT_LT(r.p90_abs_error, Bound(z, 1.0));
  std::printf("%.0f m: median %.5f m, p90 |error| %.5f m, valid %.3f\n", z, r.median_z,
              r.p90_abs_error, r.valid_fraction);
}

TEST(StereoTest, SgbmRecoversAPlaneAtOneMetre) {
  ExpectPlaneRecovered(1.0, 336, 128);  // 336..464 px: 0.86..1.19 m
}

TEST(StereoTest, SgbmRecoversAPlaneAtThreeMetres) {
  ExpectPlaneRecovered(3.0, 96, 80);  // 96..176 px: 2.27..4.17 m
}

TEST(StereoTest, DisparityAtNeedsSupportAndAgreement) {
  DisparityMap m;
  m.x0 = 10;
  m.y0 = 20;
  m.disparity = Image<float>(20, 20, 1);
  std::fill(m.disparity.data.begin(), m.disparity.data.end(), 100.0f);
  perception::DisparitySample s = perception::DisparityAt(m, Eigen::Vector2d(20, 30));
  EXPECT_TRUE(s.valid);
  EXPECT_DOUBLE_EQ(s.disparity, 100.0);
  // Outside the map: no support.
  EXPECT_FALSE(perception::DisparityAt(m, Eigen::Vector2d(0, 0)).valid);
  // Values that disagree (spread 10 px by column): rejected.
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) m.disparity.at(x, y) = 100.0f + 10.0f * static_cast<float>(x % 5);
  EXPECT_FALSE(perception::DisparityAt(m, Eigen::Vector2d(20, 30)).valid);
  // Too few valid pixels (two thirds unmatched): rejected.
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) m.disparity.at(x, y) = x % 3 ? -1.0f : 100.0f;
  EXPECT_FALSE(perception::DisparityAt(m, Eigen::Vector2d(20, 30)).valid);
  // Triangulation: Z = f B / d on the optical axis.
  const Eigen::Vector3d p = perception::Triangulate(
      Camera(0.0), kB, Eigen::Vector2d(0.5 * (kW - 1), 0.5 * (kH - 1)), 400.0);
  EXPECT_NEAR(p.y(), kF * kB / 400.0, 1e-12);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 1.0, 1e-12);
}

// The constructor refuses an invalid config as a bug of its caller (the loader validates first).
TEST(StereoTest, AnInvalidSgbmConfigIsRefusedAsABug) {
  SgbmConfig c;
  c.num_disparities = 100;  // not a multiple of 16
  const std::string what = testing::RefusedAsBug([&] { SgbmMatcher matcher(c); });
  EXPECT_EQ(what.rfind("invalid SgbmConfig: num_disparities:", 0), 0u) << what;
}

}  // namespace
}  // namespace silbench
