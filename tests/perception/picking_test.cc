// The picking-point methods on a drawn cluster: red fruit discs on a grey background with a dark
// stem above them, so that every step of the K-means/Harris/Hough method has a known answer.
#include <gtest/gtest.h>

#include <cmath>

#include "perception/refused_as_bug.h"
#include "silbench/perception/picking/picking_point.h"

namespace silbench::perception {
namespace {

constexpr int kW = 400, kH = 400;

void Disc(ImageRgb8* im, double cx, double cy, double r) {
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
        im->at(x, y, 0) = 190;
        im->at(x, y, 1) = 35;
        im->at(x, y, 2) = 40;
      }
}

// A stem of half-width `hw` from (x0, y0) to (x1, y1).
void Stem(ImageRgb8* im, double x0, double y0, double x1, double y1, double hw) {
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) {
      const double t = std::clamp(((x - x0) * dx + (y - y0) * dy) / len2, 0.0, 1.0);
      const double ex = x0 + t * dx - x, ey = y0 + t * dy - y;
      if (ex * ex + ey * ey <= hw * hw) {
        im->at(x, y, 0) = 95;
        im->at(x, y, 1) = 85;
        im->at(x, y, 2) = 70;
      }
    }
}

ImageRgb8 DrawnCluster() {
  ImageRgb8 im(kW, kH, 3);
  for (auto& v : im.data) v = 200;
  // A slanted main stem coming down to the fork at (200, 250), where the fruits hang.
  Stem(&im, 235, 60, 200, 250, 4);
  Disc(&im, 170, 285, 35);
  Disc(&im, 235, 290, 35);
  Disc(&im, 200, 330, 35);
  return im;
}

TEST(PickingTest, SegmentationFindsTheFruitDiscs) {
  const ClusterSegmentation s = SegmentCluster(DrawnCluster(), KmeansHarrisConfig{});
  ASSERT_TRUE(s.found);
  // Discs span x 135..270, y 250..365 (edges, +-1 px of rasterisation).
  EXPECT_NEAR(s.box.x, 135, 1);
  EXPECT_NEAR(s.box.x + s.box.width, 271, 1);
  EXPECT_NEAR(s.box.y, 250, 1);
  EXPECT_NEAR(s.box.y + s.box.height, 366, 1);
  // The stem (low saturation) is not fruit.
  EXPECT_EQ(s.mask.at(230, 100), 0);
}

TEST(PickingTest, MidlineIsAboveTheBoxCentre) {
  const PickingResult r = MidlinePicker(KmeansHarrisConfig{}, 0.75).Find(DrawnCluster());
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.point.x(), r.cluster_box.x + 0.5 * r.cluster_box.width, 1e-9);
  EXPECT_NEAR(r.point.y(), r.cluster_box.y - 0.75 * r.cluster_box.height, 1e-9);
}

TEST(PickingTest, KmeansHarrisFindsAPointOnTheStem) {
  KmeansHarrisConfig c;
  c.roi_height = 0.6;  // the drawn stem above the fork is long
  const PickingResult r = KmeansHarrisPicker(c).Find(DrawnCluster());
  ASSERT_TRUE(r.found) << r.failure;
  // The ROI sits above the box, centred on the centroid.
  EXPECT_EQ(r.roi.y + r.roi.height, r.cluster_box.y);
  EXPECT_NEAR(r.roi.x + 0.5 * r.roi.width, r.centroid.x(), 1.0);
  EXPECT_FALSE(r.corners.empty());
  // The Hough line follows the stem: slope dy/dx = 190 / -35.
  EXPECT_NEAR(std::atan(r.slope), std::atan(190.0 / -35.0), 0.1);
  // The point is on the stem (within its half-width plus an edge pixel) and inside the ROI.
  const double t = (r.point.y() - 60.0) / 190.0;
  const double stem_x = 235.0 - 35.0 * t;
  EXPECT_NEAR(r.point.x(), stem_x, 6.0);
  EXPECT_GE(r.point.y(), r.roi.y - 0.5);
  EXPECT_LT(r.point.y(), r.roi.y + r.roi.height);
}

TEST(PickingTest, NothingToFindIsAFailureNotAPoint) {
  ImageRgb8 grey(64, 64, 3);
  for (auto& v : grey.data) v = 128;
  const PickingResult r = KmeansHarrisPicker(KmeansHarrisConfig{}).Find(grey);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.failure, "no fruit region");
}

// Both pickers refuse an invalid config as a bug of their caller (PickingConfig::Validate, in
// the loader, holds the values they are built from); the mid-line rule its height fraction too.
TEST(PickingTest, AnInvalidConfigIsRefusedAsABug) {
  using silbench::testing::RefusedAsBug;
  KmeansHarrisConfig bad;
  bad.harris_aperture = 4;
  std::string what = RefusedAsBug([&] { KmeansHarrisPicker picker(bad); });
  EXPECT_EQ(what.rfind("invalid KmeansHarrisConfig: harris_aperture:", 0), 0u) << what;
  what = RefusedAsBug([&] { MidlinePicker picker(bad, 0.75); });
  EXPECT_EQ(what.rfind("invalid KmeansHarrisConfig: harris_aperture:", 0), 0u) << what;
  what = RefusedAsBug([&] { MidlinePicker picker(KmeansHarrisConfig{}, 3.5); });
  EXPECT_NE(what.find("height_fraction 3.5, not in [0, 3]"), std::string::npos) << what;
  EXPECT_NO_THROW(MidlinePicker(KmeansHarrisConfig{}, 3.0));
}

}  // namespace
}  // namespace silbench::perception
