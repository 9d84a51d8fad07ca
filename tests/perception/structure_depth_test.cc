// The RGB-D depth of a picking point from the structure it lies on (structure_depth.h), on a
// drawn depth image: a backdrop 1 m behind the cluster, a fruit region, a stem above it seen by
// some depth pixels. The backdrop never reaches the result.
#include "silbench/perception/picking/structure_depth.h"

#include <gtest/gtest.h>

namespace silbench::perception {
namespace {

constexpr int kW = 120, kH = 120;
constexpr float kBackdrop = 1.60f, kFruitSurface = 0.60f, kStem = 0.615f;

struct Drawn {
  Image<float> depth{kW, kH, 1};
  Image<std::uint8_t> region{kW, kH, 1};
};

// Fruits: a disc at (60, 80), r 20; a stem column x 59..60 from y 30 to 60 measured only where
// `stem_seen`; the rest backdrop.
Drawn Draw(bool stem_seen) {
  Drawn d;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      d.depth.at(x, y) = kBackdrop;
      if ((x - 60) * (x - 60) + (y - 80) * (y - 80) <= 400) {
        d.depth.at(x, y) = kFruitSurface;
        d.region.at(x, y) = 255;
      } else if (stem_seen && x >= 59 && x <= 60 && y >= 30 && y < 60) {
        d.depth.at(x, y) = kStem;
      }
    }
  return d;
}

const StructureDepthConfig kConfig{3, 0.0175, 0.15};

TEST(StructureDepthTest, APointOnTheStemTakesTheStemPixels) {
  const Drawn d = Draw(true);
  const StructureDepth z = DepthOnStructure(d.depth, d.region, {60.0, 45.0}, kConfig);
  ASSERT_TRUE(z.valid);
  EXPECT_EQ(z.source, DepthSource::kStem);
  EXPECT_FLOAT_EQ(z.z, kStem);
  EXPECT_EQ(z.support, 2 * 7);  // the stem's two columns in the 7 x 7 window
}

TEST(StructureDepthTest, APointInTheAirTakesTheClusterDepthNotTheBackdrop) {
  const Drawn d = Draw(false);
  const StructureDepth z = DepthOnStructure(d.depth, d.region, {60.0, 45.0}, kConfig);
  ASSERT_TRUE(z.valid);
  EXPECT_EQ(z.source, DepthSource::kCluster);
  EXPECT_NEAR(z.z, kFruitSurface + 0.0175, 1e-6);
  // A band wide enough to reach the backdrop would take it: the band is what keeps it out.
  const StructureDepth wide = DepthOnStructure(d.depth, d.region, {60.0, 45.0}, {3, 0.0175, 1.5});
  EXPECT_EQ(wide.source, DepthSource::kStem);
  EXPECT_FLOAT_EQ(wide.z, kBackdrop);
}

TEST(StructureDepthTest, APointOnTheFruitsTakesTheirSurfacePlusTheRadius) {
  Drawn d = Draw(true);
  // At the disc's top edge the window holds backdrop pixels too: only the region's count.
  const StructureDepth z = DepthOnStructure(d.depth, d.region, {60.0, 61.0}, kConfig);
  ASSERT_TRUE(z.valid);
  EXPECT_EQ(z.source, DepthSource::kFruit);
  EXPECT_NEAR(z.z, kFruitSurface + 0.0175, 1e-6);
  EXPECT_LT(z.support, 49);
}

TEST(StructureDepthTest, NoDepthOnTheRegionIsNoMeasurement) {
  Drawn d = Draw(true);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (d.region.at(x, y)) d.depth.at(x, y) = 0.0f;
  EXPECT_FALSE(DepthOnStructure(d.depth, d.region, {60.0, 45.0}, kConfig).valid);
  Image<std::uint8_t> other(kW / 2, kH, 1);
  EXPECT_FALSE(DepthOnStructure(d.depth, other, {60.0, 45.0}, kConfig).valid);
  EXPECT_STREQ(DepthSourceName(DepthSource::kCluster), "cluster");
}

}  // namespace
}  // namespace silbench::perception
