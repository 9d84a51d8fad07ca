// The instance-mask picking method (contour_normals.h) and its statistics: the Shapiro-Wilk test
// against scipy.stats.shapiro on fixed samples (scipy 1.10 computes in single precision: its W
// and p agree with ours to about 1e-6), the contour normals, histogram, projection and WHR
// completion on hand-drawn fruit instances.
#include "silbench/perception/picking/contour_normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "silbench/core/config_error.h"
#include "silbench/core/statistics.h"

namespace silbench::perception {
namespace {

TEST(StatisticsTest, NormalQuantileInvertsTheCdf) {
  for (const double p : {1e-10, 0.001, 0.02425, 0.1, 0.5, 0.77, 0.975, 0.999999})
    EXPECT_NEAR(NormalCdf(NormalQuantile(p)), p, 1e-12 * std::max(1.0, p / 1e-3)) << p;
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-12);
}

TEST(StatisticsTest, ShapiroWilkMatchesScipyOnKnownSamples) {
  std::vector<double> twenty(20), skewed(30);
  std::iota(twenty.begin(), twenty.end(), 1.0);
  for (int i = 0; i < 30; ++i) skewed[static_cast<std::size_t>(i)] = std::exp(0.25 * i);
  const std::vector<double> normal50 = {
      14.0818, 4.8887,  10.8362, 8.8645,  9.0947,  9.5688,  5.96,    9.5361,  8.2696,  16.646,
      10.4516, 9.2947,  9.4374,  8.6639,  7.8897,  9.2184,  10.9639, 9.5229,  11.9155, 9.6004,
      10.0485, 13.0916, 11.0902, 8.9895,  9.6343,  11.0811, 13.8702, 9.4608,  9.5129,  12.0046,
      8.2271,  9.4166,  11.7651, 11.1607, 10.183,  11.3402, 4.3437,  12.0426, 8.0807,  6.6628,
      10.5529, 11.4011, 9.1105,  7.8472,  10.0522, 9.8945,  12.8112, 11.4948, 10.3876, 12.2233};
  struct Case {
    std::vector<double> x;
    double w, p;  // scipy.stats.shapiro
  };
  const Case cases[] = {
      {{1.0, 2.0, 4.0}, 0.9642857313156128, 0.6368856430053711},
      {{2.1, 3.4, 1.9, 5.6, 4.2}, 0.9346879124641418, 0.6286678910255432},
      {{148, 154, 158, 160, 161, 162, 166, 170, 182, 195}, 0.9080491662025452, 0.2678582966327667},
      {twenty, 0.9603754281997681, 0.55137699842453},
      {skewed, 0.654542088508606, 3.626533384704089e-07},
      {normal50, 0.9684142470359802, 0.19935342669487}};
  for (const Case& c : cases) {
    const ShapiroWilk r = ShapiroWilkTest(c.x);
    ASSERT_TRUE(r.valid) << c.x.size();
    EXPECT_NEAR(r.w, c.w, 2e-6) << c.x.size();
    EXPECT_NEAR(r.p, c.p, 5e-6 * std::max(1.0, c.p * 10.0)) << c.x.size();
  }
  EXPECT_FALSE(ShapiroWilkTest({1.0, 2.0}).valid);       // too few
  EXPECT_FALSE(ShapiroWilkTest({3.0, 3.0, 3.0}).valid);  // all equal
}

constexpr int kW = 400, kH = 300;

// A fruit instance drawn as a disc, optionally with the rows above `cut_y` removed (occluded).
FruitInstance Disc(double cx, double cy, double r, double cut_y = -1.0) {
  FruitInstance f;
  int x0 = kW, y0 = kH, x1 = -1, y1 = -1;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) > r * r) continue;
      if (y < cut_y) continue;
      f.pixels.push_back(y * kW + x);
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  f.box = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
  f.centre = Eigen::Vector2d(cx, std::max(cy, cut_y));
  f.radius_px = r;
  return f;
}

PixelRect BoxOf(const std::vector<FruitInstance>& fs) {
  int x0 = kW, y0 = kH, x1 = 0, y1 = 0;
  for (const FruitInstance& f : fs) {
    x0 = std::min(x0, f.box.x);
    y0 = std::min(y0, f.box.y);
    x1 = std::max(x1, f.box.x + f.box.width);
    y1 = std::max(y1, f.box.y + f.box.height);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

// A symmetric cluster: every valid normal points up (45-135 degrees), the histogram counts all
// of them, they meet the line symmetrically, and P lands on the middle: type A.
TEST(ContourNormalsTest, ASymmetricClusterGivesAPointOnItsMiddle) {
  const std::vector<FruitInstance> fs = {Disc(170, 180, 25), Disc(230, 180, 25),
                                         Disc(200, 225, 25)};
  const PixelRect box = BoxOf(fs);
  const NormalsPickingResult r = NormalsPickingPoint(fs, kW, box, {});
  ASSERT_TRUE(r.found) << r.failure;
  EXPECT_EQ(r.type, 'A');
  EXPECT_NEAR(r.point.x(), 200.0, 1.5);
  EXPECT_NEAR(r.line_y, box.y - 0.25 * box.height, 1e-9);
  EXPECT_EQ(r.completed, 0);
  int counted = 0;
  for (int b : r.histogram) counted += b;
  EXPECT_EQ(counted, static_cast<int>(r.normals.size()));
  for (const ContourNormal& n : r.normals) {
    EXPECT_GT(n.angle_deg, 45.0);
    EXPECT_LT(n.angle_deg, 135.0);
    EXPECT_LT(n.direction.y(), 0.0);  // up in the image
    // Outward: away from its fruit's centre.
    EXPECT_GT(n.direction.dot(n.start - fs[static_cast<std::size_t>(n.fruit)].centre), 0.0);
  }
  EXPECT_EQ(r.fruit_projections.size(), 3u);
  EXPECT_EQ(r.test.n, 3);
}

// A fruit whose top a leaf hides (its box half as high as wide) is completed to the disc of its
// width: its upper normals are the whole fruit's, not the cut's straight edge.
TEST(ContourNormalsTest, AnOccludedFruitIsCompletedByItsWidthHeightRatio) {
  const FruitInstance cut = Disc(200, 200, 30, 200.0);  // the upper half removed
  const NormalsPickingResult r =
      NormalsPickingPoint({cut}, kW, cut.box, NormalsConfig{3, 45, 135, 0.8, 0.25, 0.05, 3});
  ASSERT_TRUE(r.found) << r.failure;
  EXPECT_EQ(r.completed, 1);
  double top = 1e9;
  for (const ContourNormal& n : r.normals) top = std::min(top, n.start.y());
  EXPECT_NEAR(top, 170.0, 2.0);  // the completed disc's top, 30 px above the cut
  // Without completion the cut's flat edge gives normals at 90 degrees only.
  NormalsConfig off;
  off.min_whr = 0.1;
  off.min_normals = 3;
  const NormalsPickingResult flat = NormalsPickingPoint({cut}, kW, cut.box, off);
  EXPECT_EQ(flat.completed, 0);
  int middle_bins = flat.histogram[4];
  int others = 0;
  for (int b = 0; b < 9; ++b)
    if (b != 4) others += flat.histogram[static_cast<std::size_t>(b)];
  EXPECT_GT(middle_bins, 3 * others);
}

TEST(ContourNormalsTest, TooFewNormalsIsAFailureNotAPoint) {
  const FruitInstance tiny = Disc(200, 200, 3);
  const NormalsPickingResult r = NormalsPickingPoint({tiny}, kW, tiny.box, {});
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.failure.find("valid normals"), std::string::npos);
  NormalsConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.min_angle_deg = 100;
  EXPECT_THROW(c.Validate(), ConfigError);
}

}  // namespace
}  // namespace silbench::perception
