// The paper's sparse stereo pairing of cluster boxes (box_pairing.h) on constructed pairs: a
// smooth random texture as background at one disparity and textured "clusters" at their own,
// shifted by exact sub-pixel amounts, so the pairing and the disparity have known answers.
#include "silbench/perception/stereo/box_pairing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "perception/refused_as_bug.h"
#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

constexpr int kW = 640, kH = 240;

// A band-limited random texture: a sum of sinusoids (smooth at the sub-pixel scale, so a
// fractional shift is sampled exactly).
struct Texture {
  explicit Texture(unsigned seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 24; ++i)
      waves.push_back({0.05 + 0.35 * u(g), 0.05 + 0.35 * u(g), 6.283 * u(g), 0.5 + u(g)});
  }
  double operator()(double x, double y) const {
    double s = 0;
    for (const auto& w : waves) s += w[3] * std::sin(w[0] * x + w[1] * y + w[2]);
    return std::clamp(128.0 + 14.0 * s, 0.0, 255.0);
  }
  std::vector<std::array<double, 4>> waves;
};

struct Object {
  Box left;  // where it is in the left image
  double disparity;
  Texture texture;
};

struct Pair {
  ImageRgb8 left{kW, kH, 3}, right{kW, kH, 3};
};

// Left pixel (x, y) shows object i when inside its box; the right pixel (x, y) shows what the
// left one at x + disparity shows.
Pair Render(const std::vector<Object>& objects, double background_disparity) {
  const Texture bg(99);
  Pair p;
  auto shade = [&](double xl, double y, double* v) {
    for (const Object& o : objects)
      if (xl >= o.left.x0 && xl < o.left.x1 && y >= o.left.y0 && y < o.left.y1) {
        *v = o.texture(xl, y);
        return true;
      }
    return false;
  };
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      double l = bg(x, y), r = bg(x + background_disparity, y);
      shade(x, y, &l);
      for (const Object& o : objects) {
        const double xl = x + o.disparity;
        if (xl >= o.left.x0 && xl < o.left.x1 && y >= o.left.y0 && y < o.left.y1) {
          r = o.texture(xl, y);
          break;
        }
      }
      for (int c = 0; c < 3; ++c) {
        p.left.at(x, y, c) = static_cast<std::uint8_t>(std::lround(l));
        p.right.at(x, y, c) = static_cast<std::uint8_t>(std::lround(r));
      }
    }
  return p;
}

Box Shifted(const Box& b, double dx) { return {b.x0 - dx, b.y0, b.x1 - dx, b.y1}; }

std::vector<Object> ThreeClusters() {
  return {{{100, 60, 160, 140}, 40.3, Texture(1)},
          {{300, 70, 350, 150}, 52.7, Texture(2)},
          {{480, 50, 540, 130}, 45.5, Texture(3)}};
}

TEST(BoxPairingTest, ParabolaVertexIsExactOnAQuadratic) {
  for (const double t : {-0.4, -0.1, 0.0, 0.23, 0.5}) {
    auto f = [t](double x) { return 0.9 - 0.2 * (x - t) * (x - t); };
    EXPECT_NEAR(ParabolaVertex(f(-1), f(0), f(1)), t, 1e-12) << t;
  }
  EXPECT_EQ(ParabolaVertex(0.5, 0.5, 0.5), 0.0);  // flat
  EXPECT_EQ(ParabolaVertex(0.9, 0.5, 0.1), 0.0);  // not a peak
}

// Every cluster pairs with its own right box whatever the right list's order, and its
// disparity comes out within a quarter pixel of the exact sub-pixel shift: at a half-pixel shift
// the cluster's edge column matches background at one of the two neighbouring disparities,
// which pulls the parabola towards the other (0.19 px at 45.5 px; 0.004 px on a shifted plane
// without edges, SubPixelDisparityOfAnExactShift).
TEST(BoxPairingTest, PairsEachClusterAndRecoversItsSubPixelDisparity) {
  const std::vector<Object> objects = ThreeClusters();
  const Pair p = Render(objects, 20.0);
  std::vector<Box> left, right;
  for (const Object& o : objects) left.push_back(o.left);
  // The right detector lists them in another order, and a little off (a detector's boxes).
  right = {Shifted(objects[2].left, objects[2].disparity - 2.0),
           Shifted(objects[0].left, objects[0].disparity + 1.0),
           Shifted(objects[1].left, objects[1].disparity)};
  const PairingResult r = PairBoxes(p.left, p.right, left, right, {});
  ASSERT_EQ(r.pairs.size(), 3u);
  EXPECT_TRUE(r.rejected.empty());
  const int expected_right[] = {1, 2, 0};
  for (const BoxPair& b : r.pairs) {
    EXPECT_EQ(b.right, expected_right[b.left]) << b.left;
    EXPECT_NEAR(b.disparity, objects[b.left].disparity, 0.25) << b.left;
    EXPECT_GT(b.similarity, 0.9);
    // The paired region lies inside the left box it came from.
    EXPECT_GE(b.left_region.x0, objects[b.left].left.x0 - 0.5);
    EXPECT_LE(b.left_region.x1, objects[b.left].left.x1 + 0.5);
  }
}

// One textured plane shifted by an exact fraction of a pixel (no object edges): the parabola
// vertex recovers the shift to a few hundredths of a pixel, where the integer match alone
// would be off by up to half a pixel.
TEST(BoxPairingTest, SubPixelDisparityOfAnExactShift) {
  for (const double d : {30.0, 30.1, 30.25, 30.5, 30.75, 30.9}) {
    const Pair p = Render({}, d);
    const Box l = {300, 60, 360, 140};
    const PairingResult r = PairBoxes(p.left, p.right, {l}, {Shifted(l, d)}, {});
    ASSERT_EQ(r.pairs.size(), 1u) << d;
    std::printf("shift %.2f px: disparity %.4f px\n", d, r.pairs[0].disparity);
    EXPECT_NEAR(r.pairs[0].disparity, d, 0.05) << d;
  }
}

TEST(BoxPairingTest, AClusterTheRightDetectorMissedIsRejectedNotPairedElsewhere) {
  const std::vector<Object> objects = ThreeClusters();
  const Pair p = Render(objects, 20.0);
  const std::vector<Box> left = {objects[0].left, objects[1].left, objects[2].left};
  const std::vector<Box> right = {Shifted(objects[0].left, objects[0].disparity),
                                  Shifted(objects[2].left, objects[2].disparity)};
  const PairingResult r = PairBoxes(p.left, p.right, left, right, {});
  ASSERT_EQ(r.pairs.size(), 2u);
  EXPECT_EQ(r.pairs[0].left, 0);
  EXPECT_EQ(r.pairs[0].right, 0);
  EXPECT_EQ(r.pairs[1].left, 2);
  EXPECT_EQ(r.pairs[1].right, 1);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].left, 1);
  EXPECT_NE(r.rejected[0].why.find("no right detection overlaps"), std::string::npos)
      << r.rejected[0].why;
}

TEST(BoxPairingTest, AWeakOverlapIsRejectedAtMinIou) {
  const std::vector<Object> objects = ThreeClusters();
  const Pair p = Render(objects, 20.0);
  const std::vector<Box> left = {objects[0].left};
  // The right box is off by 70 % of the cluster's height: IoU about 0.18.
  Box off = Shifted(objects[0].left, objects[0].disparity);
  off.y0 += 56;
  off.y1 += 56;
  const PairingResult r = PairBoxes(p.left, p.right, left, {off}, {});
  EXPECT_TRUE(r.pairs.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].why.find("< min_iou 0.20"), std::string::npos) << r.rejected[0].why;
  BoxPairingConfig loose;
  loose.min_iou = 0.1;
  EXPECT_EQ(PairBoxes(p.left, p.right, left, {off}, loose).pairs.size(), 1u);
}

// Adds integer noise of +-amplitude to the right image inside `b`.
void Noise(ImageRgb8* im, const Box& b, int amplitude, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_int_distribution<int> u(-amplitude, amplitude);
  for (int y = static_cast<int>(b.y0); y < static_cast<int>(b.y1); ++y)
    for (int x = static_cast<int>(b.x0); x < static_cast<int>(b.x1); ++x) {
      const int v = std::clamp(im->at(x, y, 0) + u(g), 0, 255);
      for (int c = 0; c < 3; ++c) im->at(x, y, c) = static_cast<std::uint8_t>(v);
    }
}

// The right image also shows, at x 0..50, an exact copy of cluster B's texture (a cluster
// outside the left view, say), while B's own right image and A's are a little noisy: B's
// same-row search then prefers the copy, left of A's match. The left-to-right order flips
// (A < B on the left, copy < A' on the right): the less similar pair (A's) is rejected.
TEST(BoxPairingTest, AFlippedLeftToRightOrderIsRejected) {
  const std::vector<Object> objects = {{{100, 70, 160, 150}, 40.0, Texture(1)},
                                       {{300, 70, 350, 150}, 40.0, Texture(2)}};
  Pair p = Render(objects, 10.0);
  const Box a_right = Shifted(objects[0].left, 40.0), b_right = Shifted(objects[1].left, 40.0);
  const Box copy = {0, 70, 50, 150};
  for (int y = 70; y < 150; ++y)
    for (int x = 0; x < 50; ++x)
      for (int c = 0; c < 3; ++c) p.right.at(x, y, c) = p.left.at(x + 300, y, c);
  Noise(&p.right, a_right, 2, 11);
  Noise(&p.right, b_right, 6, 12);
  const std::vector<Box> left = {objects[0].left, objects[1].left};
  const PairingResult r = PairBoxes(p.left, p.right, left, {a_right, b_right, copy}, {});
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].left, 1);
  EXPECT_EQ(r.pairs[0].right, 2);  // the copy: the method cannot tell it from B
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].left, 0);
  EXPECT_NE(r.rejected[0].why.find("order"), std::string::npos) << r.rejected[0].why;
}

// Two clusters of one texture side by side: the right one's template matches both right
// images equally; the right box goes to the left box that overlaps it better (or first).
TEST(BoxPairingTest, ARightBoxClaimedTwiceStaysWithOneLeftBox) {
  const Texture same(7);
  const std::vector<Object> objects = {{{150, 60, 200, 140}, 30.0, same},
                                       {{300, 60, 350, 140}, 30.0, Texture(8)}};
  Pair p = Render(objects, 10.0);
  // Cluster 1's right image replaced by cluster 0's texture, exactly: both left templates
  // find cluster 0's right image first (the left-most maximum).
  for (int y = 60; y < 140; ++y)
    for (int x = 120; x < 170; ++x)
      for (int c = 0; c < 3; ++c) p.left.at(x + 180, y, c) = p.left.at(x + 30, y, c);
  const std::vector<Box> left = {objects[0].left, objects[1].left};
  const std::vector<Box> right = {Shifted(objects[0].left, 30.0)};
  const PairingResult r = PairBoxes(p.left, p.right, left, right, {});
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].left, 0);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].left, 1);
  EXPECT_NE(r.rejected[0].why.find("went to left box 0"), std::string::npos) << r.rejected[0].why;
}

// The correction searches the right region back along the left row: a cleaner copy of the
// cluster further along (a repeated texture) would win it, so a correction that lands far from
// the first match rejects the box instead of pairing it at the copy's disparity.
TEST(BoxPairingTest, ACorrectionThatJumpsToARepeatedTextureIsRejected) {
  const std::vector<Object> objects = {{{100, 60, 160, 140}, 40.0, Texture(1)}};
  Pair p = Render(objects, 20.0);
  // Copy the cluster's left pixels 300 px further along the row, then dirty the original.
  std::mt19937 g(5);
  std::normal_distribution<double> noise(0.0, 12.0);
  for (int y = 60; y < 140; ++y)
    for (int x = 100; x < 160; ++x)
      for (int c = 0; c < 3; ++c) {
        p.left.at(x + 300, y, c) = p.left.at(x, y, c);
        p.left.at(x, y, c) =
            static_cast<std::uint8_t>(std::clamp(p.left.at(x, y, c) + noise(g), 0.0, 255.0));
      }
  const std::vector<Box> left = {objects[0].left};
  const std::vector<Box> right = {Shifted(objects[0].left, 40.0)};
  BoxPairingConfig loose;
  loose.max_correction_px = 100000;  // without the check: paired at the copy's 340 px
  const PairingResult wrong = PairBoxes(p.left, p.right, left, right, loose);
  ASSERT_EQ(wrong.pairs.size(), 1u);
  EXPECT_NEAR(wrong.pairs[0].disparity, 340.0, 1.0);
  const PairingResult r = PairBoxes(p.left, p.right, left, right, {});
  EXPECT_TRUE(r.pairs.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].why.find("by more than max_correction_px 32"), std::string::npos)
      << r.rejected[0].why;
}

TEST(BoxPairingTest, ConfigIsValidated) {
  BoxPairingConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.min_iou = 1.5;
  EXPECT_THROW(c.Validate(), ConfigError);
  c = {};
  c.max_disparity = 0;
  EXPECT_THROW(c.Validate(), ConfigError);
  // The pairing refuses it as a bug of its caller (the loader validates first), before it looks
  // at the images.
  const std::string what =
      silbench::testing::RefusedAsBug([&] { PairBoxes(ImageRgb8{}, ImageRgb8{}, {}, {}, c); });
  EXPECT_EQ(what.rfind("invalid BoxPairingConfig: max_disparity:", 0), 0u) << what;
}

}  // namespace
}  // namespace silbench::perception
