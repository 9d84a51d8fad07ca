// The instance-mask picking method (contour_normals.h): the contour normals, histogram,
// projection and WHR completion on hand-drawn fruit instances (its statistics:
// statistics_test.cc).
#include "silbench/perception/picking/contour_normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "perception/refused_as_bug.h"
#include "silbench/core/config_error.h"
#include "silbench/core/statistics.h"

namespace silbench::perception {
namespace {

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

// The picker refuses each of its three configs as a bug of its caller (the loader validates
// first).
TEST(ContourNormalsTest, AnInvalidConfigIsRefusedAsABug) {
  using silbench::testing::RefusedAsBug;
  NormalsConfig normals;
  normals.min_angle_deg = 100;
  std::string what = RefusedAsBug([&] { NormalsPicker picker({}, {}, normals); });
  EXPECT_EQ(what.rfind("invalid NormalsConfig: min_angle_deg:", 0), 0u) << what;
  FruitSplitConfig split;
  split.max_fruits = 0;
  what = RefusedAsBug([&] { NormalsPicker picker({}, split, {}); });
  EXPECT_EQ(what.rfind("invalid FruitSplitConfig: max_fruits:", 0), 0u) << what;
  KmeansHarrisConfig segmentation;
  segmentation.kmeans_iterations = 0;
  what = RefusedAsBug([&] { NormalsPicker picker(segmentation, {}, {}); });
  EXPECT_EQ(what.rfind("invalid KmeansHarrisConfig: kmeans_iterations:", 0), 0u) << what;
}

}  // namespace
}  // namespace silbench::perception
