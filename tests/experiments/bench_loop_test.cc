// The closed loop on rendered frames (noise and blur on): the paper's bench cell d = 7 cm,
// v = 0.5 m/s triggers every tube without false triggers, with a small Err, deterministically.
#include <gtest/gtest.h>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/report/trace_plot.h"
#include "silbench/perception/classical_detector.h"
#include "silbench/perception/trigger_pipeline.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

using silbench::testing::LoadBench;

bench::TubeBenchConfig Cell() {
  // Tubes closer than on the bench (0.8 m instead of 1.5 m) to keep the test short.
  return LoadBench({"targets.tube.diameter=0.07", "belt.speed=0.5", "targets.count=5",
                    "targets.spacing=0.8", "perception.calibration.passes=2",
                    "perception.calibration.speed=0.5"});
}

TEST(BenchLoopTest, SevenCentimetresAtHalfAMetrePerSecond) {
  const bench::TubeBenchConfig c = Cell();
  ASSERT_TRUE(c.rig.camera.motion_blur);
  ASSERT_TRUE(c.rig.camera.depth.enabled);
  ASSERT_TRUE(c.rig.camera.imager.noise);
  ASSERT_EQ(c.rig.camera.exposure_mode, sim::render::ExposureMode::kAuto);
  const bench::BenchRunResult r = bench::RunBench(c);
  const bench::RunSummary& s = r.summary;
  EXPECT_EQ(s.total, 5);
  EXPECT_EQ(s.triggered, 5);
  EXPECT_DOUBLE_EQ(s.ptrig, 1.0);
  EXPECT_EQ(s.false_triggers, 0);
  EXPECT_EQ(s.id_switches, 0);
  EXPECT_EQ(s.measured, 5);
  EXPECT_LT(s.err_mean_m, 0.03);
  EXPECT_GT(s.err_mean_m, 0.0);
  EXPECT_EQ(s.calibration_targets, 2);
  // The calibrated latency: the device's 32.5 ms, plus the wait for the next frame (0..33 ms),
  // minus the laser's 5 ms delay and the lead of a blurred, closed detection box.
  EXPECT_GT(s.calibration_latency_s, 0.0325 - 0.02);
  EXPECT_LT(s.calibration_latency_s, 0.0325 + 1.0 / 30.0);
  EXPECT_LT(std::abs(s.centre_offset_mean_m), 0.02);
  for (const bench::TargetRecord& t : r.targets) {
    EXPECT_NEAR(t.l1_m, 0.07, 0.003) << "laser length of tube " << t.id;
    EXPECT_NEAR(t.v_mps, 0.5, 0.005);
  }
  EXPECT_EQ(s.frames_dropped, 0);
  EXPECT_FALSE(r.laser.empty());
  EXPECT_EQ(r.pta.size(), 10u);  // five PTA pulses
  // The Fig. 11 plot draws both signals: laser blue and PTA red pixels are present.
  const ImageRgb8 plot = PlotTrace(r);
  int blue = 0, red = 0;
  for (std::size_t i = 0; i + 2 < plot.data.size(); i += 3) {
    blue += plot.data[i] == 40 && plot.data[i + 1] == 90 && plot.data[i + 2] == 220;
    red += plot.data[i] == 220 && plot.data[i + 1] == 50 && plot.data[i + 2] == 40;
  }
  EXPECT_GT(blue, 500);
  EXPECT_GT(red, 500);
}

TEST(BenchLoopTest, SameSeedSameResultsAndAnOverloadedDeviceDropsFrames) {
  bench::TubeBenchConfig c = Cell();
  c.rig.world.targets.count = 2;
  c.calibration.passes = 0;
  const bench::BenchRunResult a = bench::RunBench(c);
  const bench::BenchRunResult b = bench::RunBench(c);
  EXPECT_EQ(SummaryJson(a, c), SummaryJson(b, c)) << "summary.json must be byte-identical";
  EXPECT_EQ(a.summary.err_mean_m, b.summary.err_mean_m);
  EXPECT_EQ(a.summary.frames, b.summary.frames);
  ASSERT_EQ(a.pta.size(), b.pta.size());
  for (std::size_t i = 0; i < a.pta.size(); ++i) EXPECT_EQ(a.pta[i].t, b.pta[i].t);
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (std::size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].track.kalman_box.x0, b.tracks[i].track.kalman_box.x0);
  }
  // Processing time 33.3 +- 2 ms against a 33.3 ms budget: about half the frames are dropped.
  c.device.latency_ms = 33.3;
  c.device.jitter_ms = 4.0;
  const bench::BenchRunResult d = bench::RunBench(c);
  EXPECT_GT(d.summary.frames_dropped, d.summary.frames / 4);
  EXPECT_LT(d.summary.frames_dropped, 3 * d.summary.frames / 4);
}

// The scene's perception stack is perception's own config (no copy in between): a scene that
// says nothing gets perception's defaults, the tracker runs at the camera's rate and the default
// trigger line is the vertical through the image centre.
TEST(BenchLoopTest, SceneDefaultsAgreeWithPerceptionDefaults) {
  const bench::TubeBenchConfig c;
  const perception::ClassicalDetectorConfig d;
  EXPECT_EQ(c.pipeline.detector.classical.hue_min, d.hue_min);
  EXPECT_EQ(c.pipeline.detector.classical.hue_max, d.hue_max);
  EXPECT_EQ(c.pipeline.detector.classical.sat_min, d.sat_min);
  EXPECT_EQ(c.pipeline.detector.classical.sat_max, d.sat_max);
  EXPECT_EQ(c.pipeline.detector.classical.val_min, d.val_min);
  EXPECT_EQ(c.pipeline.detector.classical.open_px, d.open_px);
  EXPECT_EQ(c.pipeline.detector.classical.close_px, d.close_px);
  EXPECT_EQ(c.pipeline.detector.classical.min_area_px, d.min_area_px);
  EXPECT_EQ(c.pipeline.detector.classical.min_score, d.min_score);
  const perception::ByteTrackConfig t;
  const perception::ByteTrackConfig& mapped = c.pipeline.tracker;
  EXPECT_EQ(mapped.track_thresh, t.track_thresh);
  EXPECT_EQ(mapped.low_thresh, t.low_thresh);
  EXPECT_EQ(mapped.new_track_thresh, t.new_track_thresh);
  EXPECT_EQ(mapped.match_thresh, t.match_thresh);
  EXPECT_EQ(mapped.second_match_thresh, t.second_match_thresh);
  EXPECT_EQ(mapped.track_buffer, t.track_buffer);
  const perception::TriggerPipeline pipeline(c.pipeline, bench::PipelineCameraOf(c.rig.camera));
  const perception::TriggerLine& line = pipeline.line();
  EXPECT_EQ(line.a.x(), 424.0);
  EXPECT_EQ(line.b.y(), 480.0);
}

}  // namespace
}  // namespace silbench::experiments
