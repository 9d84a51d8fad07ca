// The D435-class depth model (render/stereo_depth.h) and the colour camera's steps
// (render/colour_camera.h): the depth error grows as z^2 and is correlated over the matching
// window, the stereo shadow lies left of a near surface with the width its geometry gives,
// flying pixels lie between the two surfaces, black and saturated colour gives no depth; the
// point spread has the set width and keeps the light; demosaicing keeps flat colour.
#include "silbench/sim/render/stereo_depth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "silbench/core/statistics.h"
#include "silbench/sim/render/colour_camera.h"
#include "silbench/sim/render/sensor_noise.h"

namespace silbench::sim::render {
namespace {

constexpr int kW = 640, kH = 480;
constexpr double kFx = 337.0;

DepthNoiseConfig D435() {
  DepthNoiseConfig c{true, 0.050, 87.0, 0.08, 0.0, 0.2, 10.0, 0.05};
  c.model = DepthNoiseConfig::Model::kStereoMatching;
  c.Validate();
  return c;
}

DepthImage Plane(float z) {
  DepthImage d(kW, kH, 1);
  for (float& v : d.data) v = z;
  return d;
}

// The error image of a plane at z under the model.
std::vector<double> PlaneError(const DepthNoiseConfig& c, float z, const NoiseBank& bank,
                               std::uint64_t seed) {
  DepthImage d = Plane(z);
  if (c.model == DepthNoiseConfig::Model::kStereoMatching) {
    ApplyStereoDepth(c, bank.Gaussian(seed, d.data.size()), seed, kFx, {}, &d);
  } else {
    ApplyDepthNoise(c, bank.Gaussian(seed, d.data.size()), &d);
  }
  std::vector<double> e(d.data.size());
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = d.data[i] - z;
  return e;
}

// Correlation of the error between pixels `lag` apart along rows.
double RowCorrelation(const std::vector<double>& e, int lag) {
  double sxy = 0, sxx = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x + lag < kW; ++x) {
      const double a = e[static_cast<std::size_t>(y) * kW + x];
      const double b = e[static_cast<std::size_t>(y) * kW + x + lag];
      sxy += a * b;
      sxx += a * a;
    }
  return sxy / sxx;
}

TEST(StereoDepthTest, ErrorGrowsAsZSquaredAndIsCorrelatedOverTheWindow) {
  const DepthNoiseConfig c = D435();
  const NoiseBank bank(5, 4u * kW * kH, 0.0);
  // RMS_z = z^2 s / (f_d B), f_d of the depth imager's 87 deg over the image's width.
  const double k = c.subpixel / (DepthFocalPx(c, kW) * c.baseline);
  for (const float z : {1.0f, 2.0f, 3.0f}) {
    const std::vector<double> e = PlaneError(c, z, bank, 11 + static_cast<std::uint64_t>(z));
    const double sd = Std(e);
    std::printf("z %.0f m: depth error std %.4f m, model %.4f m\n", z, sd, k * z * z);
    // The field is box-filtered and rescaled: its std is the model's over many windows; the
    // image holds about 3800 independent windows, so within 20 % (measured within 3 %).
    EXPECT_NEAR(sd / (k * z * z), 1.0, 0.2) << "z " << z;
  }
  const std::vector<double> e = PlaneError(c, 2.0f, bank, 21);
  EXPECT_GT(RowCorrelation(e, 1), 0.8) << "neighbours share most of their window";
  EXPECT_LT(std::abs(RowCorrelation(e, c.window_px + 2)), 0.05) << "beyond the window: none";
  DepthNoiseConfig iid = c;
  iid.model = DepthNoiseConfig::Model::kIid;
  EXPECT_LT(std::abs(RowCorrelation(PlaneError(iid, 2.0f, bank, 21), 1)), 0.05);
  // The median of a fruit-sized patch (30 px) keeps most of the correlated error, where the
  // independent one averages away.
  const auto patch_median_std = [&](const std::vector<double>& err) {
    std::vector<double> medians;
    for (int y = 0; y + 30 <= kH; y += 30)
      for (int x = 0; x + 30 <= kW; x += 30) {
        std::vector<double> p;
        for (int j = 0; j < 30; ++j)
          for (int i = 0; i < 30; ++i)
            p.push_back(err[static_cast<std::size_t>(y + j) * kW + x + i]);
        medians.push_back(Quantile(p, 0.5));
      }
    return Std(medians);
  };
  EXPECT_GT(patch_median_std(e), 3.0 * patch_median_std(PlaneError(iid, 2.0f, bank, 21)));
}

TEST(StereoDepthTest, ShadowLeftOfANearSurfaceFlyingPixelsOnItsOtherSides) {
  DepthNoiseConfig c = D435();
  c.subpixel = 0.0;  // the edges alone
  const NoiseBank bank(5, 4u * kW * kH, 0.0);
  DepthImage d = Plane(2.0f);
  for (int y = 100; y < 200; ++y)
    for (int x = 200; x < 300; ++x) d.at(x, y) = 0.5f;
  ApplyStereoDepth(c, bank.Gaussian(3, d.data.size()), 3, kFx, {}, &d);
  // f B (1/z_near - 1/z_far) = 337 * 0.05 * (2 - 0.5) = 25.3 px.
  for (int y = 100; y < 200; ++y) {
    for (int x = 175; x < 200; ++x) EXPECT_EQ(d.at(x, y), 0.0f) << x << "," << y;
    EXPECT_GT(d.at(174, y), 1.9f) << "the shadow is 25 px wide";
    for (int x = 200; x < 300; ++x) ASSERT_EQ(d.at(x, y), 0.5f) << "the surface keeps its depth";
  }
  int flying = 0, holes = 0;
  for (int y = 100; y < 200; ++y) {
    const float v = d.at(300, y);  // the far pixel right of the near surface
    if (v == 0.0f) ++holes;
    if (v > 0.5f && v < 2.0f) ++flying;
  }
  EXPECT_EQ(flying + holes, 100);
  EXPECT_NEAR(flying, 50, 20) << "flying_fraction 0.5";
  for (int x = 200; x < 300; ++x) EXPECT_TRUE(d.at(x, 99) == 0.0f || d.at(x, 99) < 2.0f);
  EXPECT_GT(d.at(250, 50), 1.9f) << "away from the edge: the far surface";
}

TEST(StereoDepthTest, BlackAndSaturatedColourGivesNoDepth) {
  const DepthNoiseConfig c = D435();
  const NoiseBank bank(5, 4u * kW * kH, 0.0);
  DepthImage d = Plane(1.0f);
  ImageRgb8 colour(kW, kH, 3);
  for (std::uint8_t& v : colour.data) v = 120;
  for (int x = 0; x < 10; ++x) {
    for (int ch = 0; ch < 3; ++ch) {
      colour.data[colour.Index(x, 10) + ch] = 2;    // black
      colour.data[colour.Index(x, 20) + ch] = 255;  // a highlight
    }
  }
  colour.data[colour.Index(0, 30)] = 255;  // saturated in one channel only: still matched
  ApplyStereoDepth(c, bank.Gaussian(3, d.data.size()), 3, kFx, colour, &d);
  for (int x = 0; x < 10; ++x) {
    EXPECT_EQ(d.at(x, 10), 0.0f);
    EXPECT_EQ(d.at(x, 20), 0.0f);
  }
  EXPECT_GT(d.at(0, 30), 0.9f);
  EXPECT_GT(d.at(100, 100), 0.9f);
}

TEST(ColourCameraTest, PointSpreadHasItsWidthAndKeepsTheLight) {
  ImageRgb8 img(61, 61, 3);
  for (int c = 0; c < 3; ++c) img.data[img.Index(30, 30) + c] = 255;
  ApplyPsf(2.0, &img);
  double sum = 0, m2 = 0;
  for (int x = 0; x < 61; ++x) {
    const double v = img.data[img.Index(x, 30)];
    sum += v;
    m2 += v * (x - 30) * (x - 30);
  }
  EXPECT_NEAR(std::sqrt(m2 / sum), 2.0, 0.3) << "the row through the impulse";
  ImageRgb8 flat(40, 30, 3);
  for (std::uint8_t& v : flat.data) v = 137;
  ImageRgb8 blurred = flat;
  ApplyPsf(0.6, &blurred);
  EXPECT_EQ(blurred.data, flat.data);
}

TEST(ColourCameraTest, DemosaicKeepsFlatColourAndSamplesOneChannelPerPixel) {
  ImageRgb8 flat(16, 12, 3);
  for (int i = 0; i < 16 * 12; ++i) {
    flat.data[3 * i] = 200;
    flat.data[3 * i + 1] = 90;
    flat.data[3 * i + 2] = 30;
  }
  const Image<std::uint8_t> raw = BayerMosaic(flat);
  EXPECT_EQ(raw.data[0], 200);      // R at (0, 0)
  EXPECT_EQ(raw.data[1], 90);       // G at (1, 0)
  EXPECT_EQ(raw.data[16 + 1], 30);  // B at (1, 1)
  EXPECT_EQ(Demosaic(raw).data, flat.data);
}

}  // namespace
}  // namespace silbench::sim::render
