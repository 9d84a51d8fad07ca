// The per-cluster drawing of `silbench picking`: every method that ran is drawn in its own slot
// (the K-means/Harris steps, each method's point), and the legend is never cut by the crop.
#include "silbench/experiments/report/picking_draw.h"

#include <gtest/gtest.h>

#include <array>

namespace silbench {
namespace {

std::array<int, 3> At(const ImageRgb8& img, int x, int y) {
  const std::uint8_t* p = &img.data[img.Index(x, y)];
  return {p[0], p[1], p[2]};
}

struct Fixture {
  ImageRgb8 left{400, 300, 3};
  perception::PickingResult kh, mid, normals;
  sim::ClusterViewTruth truth;
  Fixture() {
    for (std::uint8_t& v : left.data) v = 90;
    kh.found = true;
    kh.point = {150, 70};
    kh.has_cluster = true;
    kh.cluster_box = {110, 100, 80, 90};
    kh.roi = {120, 40, 60, 50};
    mid.found = true;
    mid.point = {250, 60};
    normals.found = true;
    normals.point = {60, 220};
    truth.cluster_visible = true;
    truth.box_px[0] = 110;
    truth.box_px[1] = 100;
    truth.box_px[2] = 190;
    truth.box_px[3] = 190;
    truth.picking_in_image = true;
    truth.picking_px = {175, 45};
  }
};

TEST(PickingDrawTest, EveryMethodThatRanIsDrawnInItsOwnSlot) {
  Fixture f;
  const ImageRgb8 out =
      experiments::DrawPicking(f.left, {&f.kh, &f.mid, &f.normals}, f.truth, /*crop=*/false);
  ASSERT_EQ(out.width, f.left.width);  // the legend is narrower than the whole image
  const int band = out.height - f.left.height;
  ASSERT_GT(band, 4 * 16) << "a legend line per method and one for P'";
  // The normals point: its triangle's base, 22 px wide, crosses (60, 220 + ~5).
  bool normals_drawn = false;
  for (int y = 220; y < 232 && !normals_drawn; ++y)
    normals_drawn = At(out, 60, band + y) == std::array<int, 3>{255, 60, 200};
  EXPECT_TRUE(normals_drawn);
  EXPECT_EQ(At(out, 150, band + 70 - 5), (std::array<int, 3>{0, 255, 0})) << "K-means/Harris +";
  EXPECT_EQ(At(out, 150, band + 40), (std::array<int, 3>{255, 200, 0})) << "the stem ROI";
  // Without the K-means/Harris method no ROI is drawn.
  const ImageRgb8 no_kh =
      experiments::DrawPicking(f.left, {nullptr, &f.mid, &f.normals}, f.truth, false);
  EXPECT_EQ(At(no_kh, 150, no_kh.height - f.left.height + 40), (std::array<int, 3>{90, 90, 90}));
  EXPECT_LT(no_kh.height, out.height) << "one legend line less";
}

TEST(PickingDrawTest, TheLegendWidensANarrowCrop) {
  Fixture f;
  f.mid.found = false;
  f.mid.failure = "no cluster region above the area threshold";
  f.normals.found = false;
  f.normals.failure = "no fruit instance";
  const ImageRgb8 out =
      experiments::DrawPicking(f.left, {&f.kh, &f.mid, &f.normals}, f.truth, true, /*margin=*/4);
  // The crop is about 90 px wide; the failure lines need more.
  EXPECT_GT(out.width, 300);
  // The picture's right of the crop is the band's colour, not stray image.
  EXPECT_EQ(At(out, out.width - 1, out.height - 1), (std::array<int, 3>{32, 32, 32}));
}

}  // namespace
}  // namespace silbench
