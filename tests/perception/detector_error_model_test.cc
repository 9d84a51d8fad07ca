// The empirical detector error model: each term changes the boxes as documented, from the
// camera's report only, and the same seed gives the same errors.
#include "silbench/perception/detector_error_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/refused_as_bug.h"
#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

// A 640x480 frame whose camera reports a 10 ms exposure, a 1 m/s belt and 1 m of depth: the blur
// length of a box is 1 * 0.01 * 500 / 1 = 5 px.
SensorFrame Frame(std::int64_t index) {
  SensorFrame f;
  f.index = index;
  f.rgb = ImageRgb8(640, 480, 3);
  f.depth = DepthImage(640, 480, 1, 1.0f);
  f.camera.intrinsics = {640, 480, 500.0, 500.0, 319.5, 239.5, {}};
  f.exposure_s = 0.01;
  f.belt_speed_encoder_mps = 1.0;
  return f;
}

std::vector<Detection> OneBox() { return {{{200.0, 100.0, 260.0, 300.0}, 0.9, 0}}; }

TEST(DetectorErrorModelTest, DisabledLeavesTheBoxesAlone) {
  DetectorErrorModelConfig c;
  c.bias_x0 = 0.3;
  c.miss = 1.0;
  const auto out = ApplyDetectorErrors(c, 1, Frame(0), OneBox());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].box.x0, 200.0);
}

TEST(DetectorErrorModelTest, BiasMovesEachEdgeByItsFraction) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.bias_x0 = 0.1;   // 6 px out
  c.bias_x1 = -0.2;  // 12 px in
  c.bias_y1 = 0.05;  // 10 px down
  const auto out = ApplyDetectorErrors(c, 1, Frame(0), OneBox());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].box.x0, 194.0);
  EXPECT_DOUBLE_EQ(out[0].box.x1, 248.0);
  EXPECT_DOUBLE_EQ(out[0].box.y0, 100.0);
  EXPECT_DOUBLE_EQ(out[0].box.y1, 310.0);
}

TEST(DetectorErrorModelTest, WidthBiasAddsPixelsAndShrinksWithTheBlur) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.bias_x = 0.5;         // 30 px out on each side of the 60 px box
  c.bias_px = -4.0;       // 4 px in
  c.blur_bias_x = -0.02;  // 5 px of blur: 0.1 of the width in, 6 px
  const auto out = ApplyDetectorErrors(c, 1, Frame(0), OneBox());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].box.x0, 200.0 - 30.0 + 4.0 + 6.0);
  EXPECT_DOUBLE_EQ(out[0].box.x1, 260.0 + 30.0 - 4.0 - 6.0);
  EXPECT_DOUBLE_EQ(out[0].box.y0, 100.0);
}

TEST(DetectorErrorModelTest, ConfidenceFallsWithTheBlurAndIsJittered) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  EXPECT_DOUBLE_EQ(ApplyDetectorErrors(c, 1, Frame(0), OneBox()).at(0).score, 0.9);
  c.score = 0.8;               // replaces the detector's 0.9
  c.score_per_blur_px = 0.05;  // 5 px of blur: 0.25 lower
  EXPECT_DOUBLE_EQ(ApplyDetectorErrors(c, 1, Frame(0), OneBox()).at(0).score, 0.55);
  SensorFrame sharp = Frame(0);
  sharp.exposure_s = 0.0;
  EXPECT_DOUBLE_EQ(ApplyDetectorErrors(c, 1, sharp, OneBox()).at(0).score, 0.8);
  c.score_noise = 0.1;
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double s = ApplyDetectorErrors(c, 5, Frame(i), OneBox()).at(0).score - 0.55;
    sum += s;
    sum2 += s * s;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 0.1, 0.005);
  c.score_noise = 0.0;
  c.score_per_blur_px = 1.0;  // clamped at 0, not negative
  EXPECT_DOUBLE_EQ(ApplyDetectorErrors(c, 1, Frame(0), OneBox()).at(0).score, 0.0);
}

// An invalid config is a bug of the caller (the loader and TriggerPipeline validate it), refused
// by both forms, enabled or not.
TEST(DetectorErrorModelTest, AnInvalidConfigIsRefusedAsABug) {
  using silbench::testing::RefusedAsBug;
  DetectorErrorModelConfig c;
  c.miss = 1.5;
  std::string what = RefusedAsBug([&] { ApplyDetectorErrors(c, 1, Frame(0), OneBox()); });
  EXPECT_EQ(what.rfind("invalid DetectorErrorModelConfig: miss:", 0), 0u) << what;
  c.enabled = true;
  const DetectedFrame described = DescribeDetections(Frame(0), OneBox());
  what = RefusedAsBug([&] { ApplyDetectorErrors(c, 1, described); });
  EXPECT_EQ(what.rfind("invalid DetectorErrorModelConfig: miss:", 0), 0u) << what;
}

// The drift: unit variance at every phase between its knots, correlated over its period and
// independent beyond it, the same for the same seed.
TEST(DetectorErrorModelTest, ScoreDriftIsCorrelatedOverItsPeriod) {
  const double period = 0.5;
  const int n = 20000;
  double s1 = 0, s2 = 0, near = 0, far = 0;
  for (int i = 0; i < n; ++i) {
    const double t = 0.0173 * i;  // every phase between knots
    const double d = ScoreDrift(11, t, period);
    EXPECT_EQ(d, ScoreDrift(11, t, period));
    s1 += d;
    s2 += d * d;
    near += d * ScoreDrift(11, t + 0.05 * period, period);
    far += d * ScoreDrift(11, t + 2.0 * period, period);
  }
  EXPECT_NEAR(s1 / n, 0.0, 0.05);
  EXPECT_NEAR(s2 / n, 1.0, 0.05);
  EXPECT_GT(near / n, 0.9);
  EXPECT_NEAR(far / n, 0.0, 0.05);
  EXPECT_NE(ScoreDrift(11, 0.3, period), ScoreDrift(12, 0.3, period));
}

TEST(DetectorErrorModelTest, DriftLowersOrRaisesTheConfidenceForAWhile) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.score = 0.7;
  c.score_drift = 0.1;
  c.score_drift_s = 1.0;
  int low_runs = 0;
  for (int i = 0; i < 300; ++i) {
    SensorFrame f = Frame(i);
    f.exposure_s = 0.0;                                  // no blur
    f.t_capture = static_cast<SimTime>(i) * 33'333'333;  // 30 frames/s: 10 s
    const double s = ApplyDetectorErrors(c, 3, f, OneBox()).at(0).score;
    EXPECT_NEAR(s, 0.7 + 0.1 * ScoreDrift(3, SimTimeToSeconds(f.t_capture), 1.0), 1e-12);
    low_runs += s < 0.6;
  }
  EXPECT_GT(low_runs, 0);    // some stretches below 0.6 ...
  EXPECT_LT(low_runs, 150);  // ... not most of them
  c.score_drift_s = 0.0;     // out of range
  EXPECT_THROW(c.Validate(), ConfigError);
}

TEST(DetectorErrorModelTest, EdgeNoiseHasItsStdAndTheSeedFixesIt) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.noise_x = 0.05;  // 3 px on a 60 px box
  c.noise_px = 1.0;  // + 1 px
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double d = ApplyDetectorErrors(c, 7, Frame(i), OneBox()).at(0).box.x0 - 200.0;
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.2);
  EXPECT_NEAR(std, 4.0, 0.2);  // 3 + 1 px; 4000 draws: the std's error is about 1 %
  const auto a = ApplyDetectorErrors(c, 7, Frame(3), OneBox());
  const auto b = ApplyDetectorErrors(c, 7, Frame(3), OneBox());
  const auto other = ApplyDetectorErrors(c, 8, Frame(3), OneBox());
  EXPECT_EQ(a[0].box.x0, b[0].box.x0);
  EXPECT_NE(a[0].box.x0, other[0].box.x0);
}

TEST(DetectorErrorModelTest, MissesRiseWithTheBlurTheCameraReports) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.miss = 0.05;
  c.miss_per_blur_px = 0.04;  // 5 px: + 0.2
  auto missed = [&](double exposure_s) {
    int m = 0;
    for (int i = 0; i < 4000; ++i) {
      SensorFrame f = Frame(i);
      f.exposure_s = exposure_s;
      m += ApplyDetectorErrors(c, 3, f, OneBox()).empty();
    }
    return m / 4000.0;
  };
  EXPECT_NEAR(BlurLengthPx(Frame(0), OneBox()[0].box), 5.0, 1e-9);
  EXPECT_NEAR(missed(0.01), 0.25, 0.025);
  EXPECT_NEAR(missed(0.0), 0.05, 0.015);  // no exposure reported: no blur term
}

TEST(DetectorErrorModelTest, BoxesAtTheBorderAndFalseBoxes) {
  DetectorErrorModelConfig c;
  c.enabled = true;
  c.miss_at_border = 1.0;
  std::vector<Detection> at_border = {{{0.0, 100.0, 30.0, 300.0}, 0.9, 0}};
  EXPECT_TRUE(ApplyDetectorErrors(c, 1, Frame(0), at_border).empty());
  EXPECT_EQ(ApplyDetectorErrors(c, 1, Frame(0), OneBox()).size(), 1u);
  c.miss_at_border = 0.0;
  c.false_positives = 0.5;
  int boxes = 0;
  for (int i = 0; i < 4000; ++i)
    boxes += static_cast<int>(ApplyDetectorErrors(c, 2, Frame(i), {}).size());
  EXPECT_NEAR(boxes / 4000.0, 0.5, 0.04);
}

}  // namespace
}  // namespace silbench::perception
