// The ONNX instance segmenter on a small graph of the YOLOv8-seg layout this test builds
// (tests/onnx/make_segmenter_test_model.py): two boxes, one per image half, whose masks are the
// red pixels in them; the masks mapped back through the letterbox; a model without prototypes
// rejected with its reason.
#include "silbench/perception/onnx_segmenter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "perception/refused_as_bug.h"
#include "silbench/core/errors.h"
#include "silbench/perception/picking/contour_normals.h"
#include "test_util.h"

namespace silbench::perception {
namespace {

using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

std::string TestModels(const std::string& script) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ScratchDir(std::string("onnxseg_") + info->name());
  std::string log;
  const int rc = RunCapturing(
      std::string(SILBENCH_PYTHON) + " " + SourceDir() + "/tests/onnx/" + script + " " + dir,
      "make_onnx", &log);
  EXPECT_EQ(rc, 0) << log;
  return dir;
}

struct Disc {
  double x, y, r;
};

ImageRgb8 RedDiscs(int w, int h, const std::vector<Disc>& discs) {
  ImageRgb8 im(w, h, 3, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (const Disc& d : discs)
        if ((x + 0.5 - d.x) * (x + 0.5 - d.x) + (y + 0.5 - d.y) * (y + 0.5 - d.y) <= d.r * d.r)
          im.at(x, y, 0) = 255;
  return im;
}

// Of the instance's pixels, the fraction inside `d`; and of d's pixels, the fraction in it.
std::pair<double, double> Overlap(const FruitInstance& f, const Disc& d, int width) {
  int inside = 0;
  for (const int i : f.pixels) {
    const double x = i % width + 0.5, y = i / width + 0.5;
    inside += (x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) <= d.r * d.r;
  }
  return {static_cast<double>(inside) / f.pixels.size(), inside / (M_PI * d.r * d.r)};
}

OnnxSegmenterConfig Config(const std::string& dir) {
  OnnxSegmenterConfig c;
  c.net.model = dir + "/seg_halves.onnx";
  c.net.input_size = 64;
  c.net.conf_thresh = 0.25;
  return c;
}

TEST(OnnxSegmenterTest, MasksAreTheRedPixelsOfEachBox) {
  const std::string dir = TestModels("make_segmenter_test_model.py");
  const OnnxSegmenter seg(Config(dir));
  EXPECT_EQ(seg.num_classes(), 1);
  EXPECT_EQ(seg.num_masks(), 2);
  // 64 x 64: the input itself. One disc in each half (the boxes span x 1..31 and 33..63).
  const std::vector<Disc> discs = {{16, 28, 9}, {46, 36, 8}};
  const std::vector<SegmentedInstance> found = seg.Segment(RedDiscs(64, 64, discs));
  ASSERT_EQ(found.size(), 2u);  // the third anchor's 0.05 is below conf_thresh
  EXPECT_DOUBLE_EQ(found[0].detection.score, 0.9f);
  EXPECT_DOUBLE_EQ(found[0].detection.box.x0, 1.0);
  EXPECT_DOUBLE_EQ(found[0].detection.box.x1, 31.0);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto [precision, recall] = Overlap(found[k].mask, discs[k], 64);
    // The prototypes are at a quarter of the input: the outline is good to about 2 px.
    EXPECT_GT(precision, 0.85) << k;
    EXPECT_GT(recall, 0.85) << k;
    EXPECT_LT((found[k].mask.centre - Eigen::Vector2d(discs[k].x - 0.5, discs[k].y - 0.5)).norm(),
              2.5)
        << k;
    EXPECT_NEAR(found[k].mask.radius_px, discs[k].r, 2.5) << k;
    EXPECT_TRUE(std::is_sorted(found[k].mask.pixels.begin(), found[k].mask.pixels.end()));
  }
  // The same scene at twice the size, letterboxed into the 64 px input: the same instances,
  // twice as large, in image pixels.
  std::vector<Disc> twice;
  for (const Disc& d : discs) twice.push_back({2 * d.x, 2 * d.y, 2 * d.r});
  const std::vector<SegmentedInstance> big = seg.Segment(RedDiscs(128, 128, twice));
  ASSERT_EQ(big.size(), 2u);
  EXPECT_DOUBLE_EQ(big[0].detection.box.x0, 2.0);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto [precision, recall] = Overlap(big[k].mask, twice[k], 128);
    EXPECT_GT(precision, 0.85) << k;
    EXPECT_GT(recall, 0.85) << k;
  }
  // A blank image: boxes, but no mask pixel, so no instance.
  EXPECT_TRUE(seg.Segment(ImageRgb8(64, 64, 3, 0)).empty());
}

TEST(OnnxSegmenterTest, ADetectorWithoutPrototypesIsRejectedNamingTheModel) {
  const std::string dir = TestModels("make_detector_test_models.py");
  OnnxSegmenterConfig c;
  c.net.model = dir + "/v8_pixels.onnx";
  c.net.input_size = 64;
  try {
    const OnnxSegmenter seg(c);
    FAIL() << "a detection model was taken for a segmenter";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("prototypes [1, M, H, W]"), std::string::npos) << e.message();
    EXPECT_NE(std::string(e.what()).find("v8_pixels.onnx"), std::string::npos) << e.what();
  }
  c.net.model = dir + "/missing.onnx";
  EXPECT_THROW(OnnxSegmenter{c}, InputError);
  c = Config(TestModels("make_segmenter_test_model.py"));
  c.net.classes = {1};
  EXPECT_THROW(OnnxSegmenter{c}, InputError);
  c.net.classes = {};
  c.mask_threshold = 1.0;
  EXPECT_THROW(c.Validate(), ConfigError);
  // The constructor refuses it as a bug (the loader validates first), before loading the model.
  const std::string what = silbench::testing::RefusedAsBug([&] { OnnxSegmenter seg(c); });
  EXPECT_EQ(what.rfind("invalid OnnxSegmenterConfig: mask_threshold:", 0), 0u) << what;
}

// The normals method on its instance masks from the segmenter instead of the classical split:
// two touching fruits, one in each of the model's boxes, give the same two instances and nearly
// the same picking point (the prototypes are 25 image pixels apart here).
TEST(OnnxSegmenterTest, TheNormalsMethodTakesTheSegmentersMasks) {
  OnnxSegmenterConfig c = Config(TestModels("make_segmenter_test_model.py"));
  const OnnxSegmenter seg(c);
  const std::vector<Disc> discs = {{150, 230, 55}, {250, 230, 55}};
  const ImageRgb8 rgb = RedDiscs(400, 400, discs);
  const std::vector<SegmentedInstance> found = seg.Segment(rgb);
  ASSERT_EQ(found.size(), 2u);
  KmeansHarrisConfig k;
  k.min_region_area = 100;
  const FruitSplitConfig split{5.0, 10.0, 0.9, 64, 30.0};
  NormalsPickingResult classical_details, learned_details;
  const PickingResult classical = NormalsPicker(k, split, {}).Find(rgb, &classical_details);
  const PickingResult learned = NormalsPicker(k, split, {}, &seg).Find(rgb, &learned_details);
  ASSERT_TRUE(classical.found) << classical.failure;
  ASSERT_TRUE(learned.found) << learned.failure;
  std::printf("classical P (%.1f, %.1f), segmenter P (%.1f, %.1f)\n", classical.point.x(),
              classical.point.y(), learned.point.x(), learned.point.y());
  EXPECT_LT((classical.point - learned.point).norm(), 12.0);
  EXPECT_NEAR(learned.point.x(), 200.0, 12.0);  // the pair is symmetric about x = 200
  EXPECT_EQ(classical_details.fruit_projections.size(), 2u);
  EXPECT_EQ(learned_details.fruit_projections.size(), 2u);
  // Keep only the 0.9 box: the method sees the one fruit the segmenter gives it.
  c.net.conf_thresh = 0.85;
  const OnnxSegmenter one(c);
  NormalsPickingResult one_details;
  NormalsPicker(k, split, {}, &one).Find(rgb, &one_details);
  EXPECT_EQ(one_details.fruit_projections.size(), 1u);
}

}  // namespace
}  // namespace silbench::perception
