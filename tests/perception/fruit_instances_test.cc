// The classical instance split of a fruit region (fruit_instances.h) on hand-drawn masks, and a
// fruit's 3D centre from a drawn depth image.
#include "silbench/perception/picking/fruit_instances.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace silbench::perception {
namespace {

struct Disc {
  double x, y, r;
};

Image<std::uint8_t> Draw(int w, int h, const std::vector<Disc>& discs) {
  Image<std::uint8_t> m(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (const Disc& d : discs)
        if ((x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) <= d.r * d.r) m.at(x, y) = 255;
  return m;
}

// The instance whose centre is nearest to `d`.
const FruitInstance* Nearest(const std::vector<FruitInstance>& fs, const Disc& d) {
  const FruitInstance* best = nullptr;
  for (const FruitInstance& f : fs)
    if (!best || (f.centre - Eigen::Vector2d(d.x, d.y)).norm() <
                     (best->centre - Eigen::Vector2d(d.x, d.y)).norm())
      best = &f;
  return best;
}

TEST(FruitInstancesTest, OverlappingDiscsSplitIntoOneInstanceEach) {
  const std::vector<Disc> discs = {{60, 60, 22}, {98, 66, 18}, {74, 98, 16}, {130, 100, 20}};
  const Image<std::uint8_t> m = Draw(180, 150, discs);
  const std::vector<FruitInstance> fs = SplitFruits(m, {});
  ASSERT_EQ(fs.size(), discs.size());
  std::size_t pixels = 0;
  for (const Disc& d : discs) {
    const FruitInstance* f = Nearest(fs, d);
    EXPECT_LT((f->centre - Eigen::Vector2d(d.x, d.y)).norm(), 2.0) << d.x;
    EXPECT_NEAR(f->radius_px, d.r, 1.5) << d.x;
    // Its pixels are mostly its own disc's.
    int inside = 0;
    for (const int i : f->pixels) {
      const int x = i % m.width, y = i / m.width;
      inside += (x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) <= d.r * d.r;
    }
    EXPECT_GT(inside, 0.97 * f->pixels.size()) << d.x;
    EXPECT_GT(f->pixels.size(), 0.7 * M_PI * d.r * d.r) << d.x;
    pixels += f->pixels.size();
  }
  // Every region pixel belongs to exactly one instance.
  EXPECT_EQ(pixels, static_cast<std::size_t>(std::count(m.data.begin(), m.data.end(), 255)));
  EXPECT_GE(fs[0].radius_px, fs[1].radius_px);  // deepest first
}

// The split works in the region's box and a margin: a small region in a large image, or one cut
// by the image's edge, splits exactly as in an image of its own size shifted (same centres,
// radii, pixels, boxes).
TEST(FruitInstancesTest, TheSplitDoesNotDependOnWhereTheRegionLiesInTheImage) {
  const std::vector<Disc> discs = {{40, 30, 14}, {62, 34, 12}, {50, 52, 11}};
  const int dx = 600, dy = 400, w = 100, h = 80;
  std::vector<Disc> moved;
  for (const Disc& d : discs) moved.push_back({d.x + dx, d.y + dy, d.r});
  const std::vector<FruitInstance> small = SplitFruits(Draw(w, h, discs), {});
  const std::vector<FruitInstance> large = SplitFruits(Draw(1000, 700, moved), {});
  ASSERT_EQ(small.size(), 3u);
  ASSERT_EQ(large.size(), small.size());
  for (std::size_t k = 0; k < small.size(); ++k) {
    EXPECT_EQ(large[k].centre, small[k].centre + Eigen::Vector2d(dx, dy)) << k;
    EXPECT_EQ(large[k].radius_px, small[k].radius_px) << k;
    EXPECT_EQ(large[k].box.x, small[k].box.x + dx) << k;
    EXPECT_EQ(large[k].box.y, small[k].box.y + dy) << k;
    EXPECT_EQ(large[k].box.width, small[k].box.width) << k;
    ASSERT_EQ(large[k].pixels.size(), small[k].pixels.size()) << k;
    for (std::size_t i = 0; i < small[k].pixels.size(); ++i) {
      const int x = small[k].pixels[i] % w, y = small[k].pixels[i] / w;
      EXPECT_EQ(large[k].pixels[i], (y + dy) * 1000 + x + dx) << k;
    }
  }
  // Cut by the left and top edges: the same as in an image twice as large cut there too.
  const std::vector<Disc> edge = {{6, 5, 14}, {28, 9, 12}};
  const std::vector<FruitInstance> a = SplitFruits(Draw(60, 40, edge), {});
  const std::vector<FruitInstance> b = SplitFruits(Draw(900, 500, edge), {});
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].centre, b[k].centre) << k;
    EXPECT_EQ(a[k].radius_px, b[k].radius_px) << k;
    EXPECT_EQ(a[k].pixels.size(), b[k].pixels.size()) << k;
  }
}

TEST(FruitInstancesTest, OneFruitEvenWhenOvalOrNotchedIsOneInstance) {
  Image<std::uint8_t> m(120, 100, 1);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 120; ++x) {
      const double u = (x - 60) / 34.0, v = (y - 50) / 24.0;
      if (u * u + v * v <= 1.0) m.at(x, y) = 255;
    }
  for (int y = 20; y < 32; ++y) m.at(60, y) = 0;  // a stalk's shadow notch
  const std::vector<FruitInstance> fs = SplitFruits(m, {5.0, 10.0, 0.7, 64, 30.0});
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_NEAR(fs[0].centre.x(), 60.0, 8.0);  // the deepest inscribed disc, beside the notch
  EXPECT_EQ(fs[0].box.width, 69);
  EXPECT_TRUE(SplitFruits(Image<std::uint8_t>(40, 40, 1), {}).empty());
}

TEST(FruitInstancesTest, ACentreFromTheFruitsOwnDepthPlusTheRadius) {
  const Disc d{50, 40, 15};
  const Image<std::uint8_t> m = Draw(100, 80, {d});
  const std::vector<FruitInstance> fs = SplitFruits(m, {});
  ASSERT_EQ(fs.size(), 1u);
  Image<float> depth(100, 80, 1);
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 100; ++x) depth.at(x, y) = 2.0f;  // backdrop
  for (const int i : fs[0].pixels) depth.data[static_cast<std::size_t>(i)] = 0.80f;
  depth.at(50, 40) = 0.0f;  // a hole: no measurement
  const CameraIntrinsics k{100, 80, 400.0, 400.0, 50.0, 40.0, {}};
  const FruitCentre c = LocateFruit(depth, fs[0], k, 0.0175);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.camera.z(), 0.8175, 1e-6);
  EXPECT_NEAR(c.camera.x(), 0.0, 0.01);
  EXPECT_NEAR(c.camera.y(), 0.0, 0.01);
  for (const int i : fs[0].pixels) depth.data[static_cast<std::size_t>(i)] = 0.0f;
  EXPECT_FALSE(LocateFruit(depth, fs[0], k, 0.0175).valid);
}

}  // namespace
}  // namespace silbench::perception
