// The ONNX detector on small graphs this test builds (tests/onnx/make_detector_test_models.py):
// both output layouts, the letterbox and stretch mappings to the pixel, NMS per class, the kept
// classes, and every bad model rejected with its reason before anything is written.
#include "silbench/perception/onnx_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "perception/refused_as_bug.h"
#include "silbench/core/errors.h"
#include "silbench/perception/detector_config.h"
#include "test_util.h"

namespace silbench::perception {
namespace {

using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

// The test graphs, written into a scratch folder of this test.
std::string TestModels() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ScratchDir(std::string("onnx_") + info->name());
  std::string log;
  const int rc = RunCapturing(std::string(SILBENCH_PYTHON) + " " + SourceDir() +
                                  "/tests/onnx/make_detector_test_models.py " + dir,
                              "make_onnx", &log);
  EXPECT_EQ(rc, 0) << log;
  return dir;
}

// A black image with a white vertical band over columns [x0, x1).
SensorFrame BandFrame(int width, int height, int x0, int x1) {
  SensorFrame f;
  f.rgb = ImageRgb8(width, height, 3, 0);
  for (int y = 0; y < height; ++y) {
    for (int x = x0; x < x1; ++x) {
      for (int c = 0; c < 3; ++c) f.rgb.at(x, y, c) = 255;
    }
  }
  return f;
}

OnnxDetectorConfig ConfigFor(const std::string& model) {
  OnnxDetectorConfig c;
  c.model = model;
  c.input_size = 64;
  return c;
}

void ExpectBox(const Detection& d, double x0, double y0, double x1, double y1, int class_id,
               double score) {
  EXPECT_NEAR(d.box.x0, x0, 1e-6);
  EXPECT_NEAR(d.box.y0, y0, 1e-6);
  EXPECT_NEAR(d.box.x1, x1, 1e-6);
  EXPECT_NEAR(d.box.y1, y1, 1e-6);
  EXPECT_EQ(d.class_id, class_id);
  EXPECT_NEAR(d.score, score, 1e-6);
}

TEST(OnnxDetectorTest, LetterboxArithmeticIsUltralytics) {
  // 848 x 480 into 320: gain 320/848, 320 x 181 resized, 139 rows of padding split 69 / 70.
  const InputTransform t = InputTransformFor(848, 480, 320, ResizeMode::kLetterbox);
  EXPECT_DOUBLE_EQ(t.scale_x, 320.0 / 848.0);
  EXPECT_EQ(t.resized_width, 320);
  EXPECT_EQ(t.resized_height, 181);
  EXPECT_EQ(t.pad_top, 69);
  EXPECT_EQ(t.pad_bottom, 70);
  EXPECT_EQ(t.pad_left, 0);
  EXPECT_EQ(t.pad_right, 0);
  EXPECT_EQ(t.pad_y, 69.0);
  // An input box back to the image, clipped to it.
  const Box b = ToImagePixels({-10.0, 69.0, 160.0, 260.0}, t, 848, 480);
  EXPECT_DOUBLE_EQ(b.x0, 0.0);
  EXPECT_DOUBLE_EQ(b.y0, 0.0);
  EXPECT_DOUBLE_EQ(b.x1, 424.0);
  EXPECT_DOUBLE_EQ(b.y1, 480.0);
  const InputTransform s = InputTransformFor(848, 480, 320, ResizeMode::kStretch);
  EXPECT_DOUBLE_EQ(s.scale_y, 320.0 / 480.0);
  EXPECT_EQ(s.pad_top + s.pad_bottom + s.pad_left + s.pad_right, 0);
}

TEST(OnnxDetectorTest, DecodesTheV8LayoutThroughTheLetterbox) {
  const std::string dir = TestModels();
  const OnnxDetector det(ConfigFor(dir + "/v8_pixels.onnx"));
  EXPECT_EQ(det.layout().layout, YoloLayout::kV8);
  EXPECT_EQ(det.layout().num_classes, 2);
  EXPECT_EQ(det.layout().num_anchors, 64);
  // 128 x 64 → 64 x 32 at gain 0.5, 16 rows of padding on top: the band at x 40..41 lands on
  // input column 20, which fires anchor 20 of class 0 (score 1).
  const std::vector<Detection> d = det.Detect(BandFrame(128, 64, 40, 42));
  ASSERT_EQ(d.size(), 3u);
  ExpectBox(d[0], 33, 25, 49, 41, 0, 1.0);  // anchor 20: input [16.5, 28.5, 24.5, 36.5]
  ExpectBox(d[1], 35, 25, 51, 41, 1, 0.9);  // anchor 21, class 1: overlaps, another class
  ExpectBox(d[2], 3, 25, 19, 41, 1, 0.8);   // anchor 5; anchor 6 (0.75, IoU 7/9) suppressed
  // Without the band, class 0 never fires.
  EXPECT_EQ(det.Detect(BandFrame(128, 64, 0, 0)).size(), 2u);
}

TEST(OnnxDetectorTest, StretchMapsEachAxisOnItsOwn) {
  const std::string dir = TestModels();
  OnnxDetectorConfig c = ConfigFor(dir + "/v8_pixels.onnx");
  c.resize = ResizeMode::kStretch;
  const std::vector<Detection> d = OnnxDetector(c).Detect(BandFrame(128, 64, 40, 42));
  ASSERT_EQ(d.size(), 3u);
  ExpectBox(d[0], 33, 28.5, 49, 36.5, 0, 1.0);  // x / 0.5, y / 1
}

TEST(OnnxDetectorTest, LetterboxPadsWithGrey114) {
  const std::string dir = TestModels();
  OnnxDetectorConfig c = ConfigFor(dir + "/v8_pixels.onnx");
  c.conf_thresh = 0.44;
  c.classes = {0};
  // 64 x 128 → 32 x 64, 16 columns of padding left and right: anchors 0..15 and 48..63 see the
  // padding (114 / 255 = 0.447), the black image between them nothing.
  const std::vector<Detection> d = OnnxDetector(c).Detect(BandFrame(64, 128, 0, 0));
  ASSERT_FALSE(d.empty());
  for (const Detection& x : d) {
    EXPECT_NEAR(x.score, 114.0 / 255.0, 1e-6);
    // Anchors 0..15 map left of the image, 48..63 right of it: every box is clipped to an edge.
    EXPECT_TRUE(x.box.x0 == 0.0 || x.box.x1 == 64.0) << x.box.x0 << " " << x.box.x1;
  }
}

TEST(OnnxDetectorTest, KeepsOnlyTheChosenClasses) {
  const std::string dir = TestModels();
  OnnxDetectorConfig c = ConfigFor(dir + "/v8_pixels.onnx");
  c.classes = {1};
  const std::vector<Detection> d = OnnxDetector(c).Detect(BandFrame(128, 64, 40, 42));
  // Anchor 20's best class is 0: it is dropped, not demoted to class 1 (as Ultralytics does).
  ASSERT_EQ(d.size(), 2u);
  ExpectBox(d[0], 35, 25, 51, 41, 1, 0.9);
  ExpectBox(d[1], 3, 25, 19, 41, 1, 0.8);
}

TEST(OnnxDetectorTest, DecodesTheV5LayoutWithObjectness) {
  const std::string dir = TestModels();
  const OnnxDetector det(ConfigFor(dir + "/v5_pixels.onnx"));
  EXPECT_EQ(det.layout().layout, YoloLayout::kV5);
  EXPECT_EQ(det.layout().num_classes, 2);
  const std::vector<Detection> d = det.Detect(BandFrame(128, 64, 40, 42));
  ASSERT_EQ(d.size(), 1u);
  ExpectBox(d[0], 33, 25, 49, 41, 0, 0.9);  // objectness 1 x class probability 0.9
}

TEST(OnnxDetectorTest, OutputLayoutsFromShapes) {
  EXPECT_EQ(OutputLayoutOf({1, 5, 2100}, YoloLayout::kAuto).layout, YoloLayout::kV8);
  EXPECT_EQ(OutputLayoutOf({1, 5, 2100}, YoloLayout::kAuto).num_classes, 1);
  EXPECT_EQ(OutputLayoutOf({1, 25200, 85}, YoloLayout::kAuto).layout, YoloLayout::kV5);
  EXPECT_EQ(OutputLayoutOf({1, 25200, 85}, YoloLayout::kAuto).num_classes, 80);
  EXPECT_EQ(OutputLayoutOf({1, 84, 84}, YoloLayout::kV8).num_anchors, 84);
  EXPECT_THROW(OutputLayoutOf({1, 84, 84}, YoloLayout::kAuto), std::invalid_argument);
  EXPECT_THROW(OutputLayoutOf({1, 3, 64}, YoloLayout::kAuto), std::invalid_argument);
  EXPECT_THROW(OutputLayoutOf({5, 2100}, YoloLayout::kAuto), std::invalid_argument);
  EXPECT_THROW(OutputLayoutOf({2, 5, 2100}, YoloLayout::kAuto), std::invalid_argument);
  EXPECT_THROW(OutputLayoutOf({1, 2100, 5}, YoloLayout::kV5), std::invalid_argument);
}

TEST(OnnxDetectorTest, NmsPerClassHandWorked) {
  const auto det = [](double x0, double score, int cls) {
    return Detection{{x0, 0, x0 + 10, 10}, score, cls};
  };
  // IoU of boxes 2 apart: 8/12 = 0.67; 1 apart: 9/11 = 0.82.
  const std::vector<Detection> in{det(0, 0.5, 0), det(1, 0.9, 0), det(3, 0.9, 0), det(1, 0.7, 1),
                                  det(40, 0.1, 0)};
  const std::vector<Detection> out = NmsPerClass(in, 0.7, 10);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].box.x0, 1);  // 0.9 tie: the earlier first
  EXPECT_EQ(out[1].box.x0, 3);  // IoU 0.67 with it: kept
  EXPECT_EQ(out[2].box.x0, 1);  // class 1 is not suppressed by class 0
  EXPECT_EQ(out[2].class_id, 1);
  EXPECT_EQ(out[3].box.x0, 40);  // x0 = 0 (IoU 0.82 with x0 = 1) is gone
  EXPECT_EQ(NmsPerClass(in, 0.7, 2).size(), 2u);
}

void ExpectRejected(const OnnxDetectorConfig& c, const std::string& why) {
  try {
    const OnnxDetector d(c);
    ADD_FAILURE() << c.model << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), c.model);
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(OnnxDetectorTest, BadModelsAreRejectedWithTheReason) {
  const std::string dir = TestModels();
  ExpectRejected(ConfigFor(dir + "/missing.onnx"), "model file not found");
  ExpectRejected(ConfigFor(dir + "/not_onnx.onnx"), "cannot import");
  ExpectRejected(ConfigFor(dir + "/unknown_op.onnx"), "SilbenchNoSuchOp");
  ExpectRejected(ConfigFor(dir + "/unknown_op.onnx"), "tools/onnx_for_opencv.py");
  ExpectRejected(ConfigFor(dir + "/bad_layout.onnx"), "no known layout");
  OnnxDetectorConfig wrong_size = ConfigFor(dir + "/v8_pixels.onnx");
  wrong_size.input_size = 96;
  ExpectRejected(wrong_size, "input_size");
  OnnxDetectorConfig bad_class = ConfigFor(dir + "/v8_pixels.onnx");
  bad_class.classes = {0, 2};
  ExpectRejected(bad_class, "class id 2");
}

TEST(OnnxDetectorTest, ConfigRanges) {
  OnnxDetectorConfig c;
  c.input_size = 300;
  EXPECT_THROW(c.Validate(), ConfigError);
  c = {};
  c.conf_thresh = 1.5;
  EXPECT_THROW(c.Validate(), ConfigError);
  c = {};
  c.classes = {-1};
  EXPECT_THROW(c.Validate(), ConfigError);
  DetectorConfig d;
  d.kind = DetectorKind::kOnnx;
  EXPECT_THROW(d.Validate(), ConfigError);  // no model
  d.onnx.model = "m.onnx";
  EXPECT_NO_THROW(d.Validate());
}

// The constructor refuses an invalid config as a bug (the loader validates first), before it
// looks for the model.
TEST(OnnxDetectorTest, AnInvalidConfigIsRefusedAsABug) {
  OnnxDetectorConfig c;
  c.model = "no_such_model.onnx";
  c.conf_thresh = 1.5;
  const std::string what = silbench::testing::RefusedAsBug([&] { OnnxDetector detector(c); });
  EXPECT_EQ(what.rfind("invalid OnnxDetectorConfig: conf_thresh:", 0), 0u) << what;
}

// The scene's perception.detector keys choose and configure the ONNX detector.
TEST(OnnxSceneTest, SceneKeysChooseTheModel) {
  const std::string dir = TestModels();
  const silbench::bench::TubeBenchConfig c = silbench::testing::LoadBench(
      {"perception.detector.kind=onnx", "perception.detector.model=" + dir + "/v8_pixels.onnx",
       "perception.detector.input_size=64", "perception.detector.classes=[1]",
       "perception.detector.resize=stretch", "perception.detector.conf_thresh=0.3"});
  const DetectorConfig& d = c.pipeline.detector;
  EXPECT_EQ(d.kind, DetectorKind::kOnnx);
  EXPECT_EQ(d.onnx.model, dir + "/v8_pixels.onnx");
  EXPECT_EQ(d.onnx.classes, std::vector<int>{1});
  EXPECT_EQ(d.onnx.resize, ResizeMode::kStretch);
  EXPECT_EQ(DetectorLabel(d), "onnx:v8_pixels.onnx");
  EXPECT_EQ(MakeDetector(d)->Name(), "onnx:v8_pixels.onnx");

  // In the file, a relative model path is relative to the scene file's folder.
  silbench::bench::SceneLoadOptions o;
  o.assets_dir = SourceDir() + "/assets";
  const silbench::bench::TubeBenchConfig f = silbench::bench::LoadSceneFromString(
      "perception:\n  detector:\n    kind: onnx\n    model: v8_pixels.onnx\n    input_size: 64\n",
      "inline.yaml", dir, o);
  EXPECT_EQ(f.pipeline.detector.onnx.model, dir + "/v8_pixels.onnx");
}

std::string LoadError(const std::vector<std::string>& overrides) {
  try {
    silbench::testing::LoadBench(overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(OnnxSceneTest, BadModelsAndKeysAreInputErrors) {
  const std::string dir = TestModels();
  const std::string kind = "perception.detector.kind=onnx";
  const std::string size = "perception.detector.input_size=64";
  const std::string model = "perception.detector.model=";
  std::string e = LoadError({kind, model + dir + "/not_onnx.onnx", size});
  EXPECT_NE(e.find("perception.detector.model"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot import"), std::string::npos) << e;
  e = LoadError({kind, model + dir + "/v8_pixels.onnx", size, "perception.detector.classes=[5]"});
  EXPECT_NE(e.find("class id 5"), std::string::npos) << e;
  EXPECT_NE(e.find("allowed 0..1"), std::string::npos) << e;
  e = LoadError({kind, model + dir + "/v8_pixels.onnx", "perception.detector.input_size=100"});
  EXPECT_NE(e.find("multiple of 32"), std::string::npos) << e;
  e = LoadError({"perception.detector.kind=yolo"});
  EXPECT_NE(e.find("must be one of classical, onnx"), std::string::npos) << e;
  e = LoadError({"perception.detector.classes=[0, x]"});
  EXPECT_NE(e.find("perception.detector.classes[1]"), std::string::npos) << e;
  e = LoadError({"perception.detector.resize=crop"});
  EXPECT_NE(e.find("letterbox, stretch"), std::string::npos) << e;
  // A classical scene does not look at the model keys' file.
  EXPECT_EQ(LoadError({model + dir + "/missing.onnx"}), "(accepted)");
}

TEST(OnnxSceneTest, RunWithABadModelExitsTwoAndWritesNothing) {
  const std::string dir = TestModels();
  const std::string out = dir + "/run";
  std::string log;
  const int rc = RunCapturing(std::string(SILBENCH_CLI) + " run " + SourceDir() +
                                  "/scenes/tube_bench.yaml --set perception.detector.kind=onnx "
                                  "--set perception.detector.model=" +
                                  dir + "/unknown_op.onnx --targets 1 --out " + out,
                              "onnx_run", &log);
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("SilbenchNoSuchOp"), std::string::npos) << log;
  EXPECT_NE(log.find("tools/onnx_for_opencv.py"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace silbench::perception
