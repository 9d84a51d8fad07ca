// Bench runs with an external stack: the shipped scenes are the default bench with a client; the
// perception.external keys refuse bad values by name; the Python ONNX client in detections mode
// gives the in-process detector's trigger results, run after run; the events-mode client is
// scored against the laser; the oscilloscope-style scorer and measured timing on their own; and
// `silbench run` with a client that crashes leaves OUT.incomplete, never OUT.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "perception/refused_as_bug.h"
#include "silbench/bench/loop/bench_run.h"
#include "silbench/bench/loop/edge_device.h"
#include "silbench/bench/loop/trigger_scoring.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/formats/run_formats.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

using silbench::testing::ReadText;
using silbench::testing::SourceDir;

std::string ExternalScene() { return SourceDir() + "/scenes/tube_bench_external.yaml"; }
std::string EventsScene() { return SourceDir() + "/scenes/tube_bench_external_events.yaml"; }

// A short cell: three tubes 0.8 m apart at 0.5 m/s, one calibration pass.
const std::vector<std::string> kShort = {"targets.count=3", "targets.spacing=0.8", "belt.speed=0.5",
                                         "perception.calibration.passes=1",
                                         "perception.calibration.speed=0.5"};

bench::TubeBenchConfig Load(const std::string& scene, std::vector<std::string> overrides = {}) {
  bench::SceneLoadOptions o;
  o.overrides = std::move(overrides);
  return bench::LoadScene(scene, o);
}

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The scene without its header comment and its perception.stack / perception.external lines.
std::string WithoutExternal(const std::string& text) {
  std::istringstream in(text);
  std::string out, line;
  bool header = true, external = false;
  while (std::getline(in, line)) {
    if (header && line.rfind("# The trunk/tube trigger bench", 0) != 0) continue;
    header = false;
    if (line.rfind("  stack: external", 0) == 0 || line.rfind("  external:", 0) == 0) {
      external = true;
      continue;
    }
    if (external && line.rfind("    ", 0) == 0) continue;
    external = false;
    out += line + "\n";
  }
  return out;
}

TEST(DutSceneTest, TheExternalScenesAreTheDefaultBenchWithAClient) {
  const std::string bench = ReadText(SourceDir() + "/scenes/tube_bench.yaml");
  ASSERT_FALSE(bench.empty());
  EXPECT_EQ(WithoutExternal(ReadText(ExternalScene())), bench);
  EXPECT_EQ(WithoutExternal(ReadText(EventsScene())), bench);
  const bench::TubeBenchConfig d = Load(ExternalScene());
  EXPECT_EQ(d.pipeline.stack, perception::PerceptionStack::kExternal);
  EXPECT_EQ(d.pipeline.external.mode, perception::ExternalMode::kDetections);
  EXPECT_EQ(d.pipeline.external.working_dir,
            std::filesystem::path(SourceDir()).lexically_normal().string());
  EXPECT_EQ(Load(EventsScene()).pipeline.external.mode, perception::ExternalMode::kEvents);
}

void ExpectRefused(const std::vector<std::string>& overrides, const std::string& part) {
  try {
    Load(ExternalScene(), overrides);
    ADD_FAILURE() << "accepted: " << overrides.back();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(DutSceneTest, BadExternalKeysAreNamed) {
  ExpectRefused({"perception.stack=remote"}, "must be one of builtin, external, got 'remote'");
  ExpectRefused({"perception.external.mode=tracks"}, "must be one of detections, events");
  ExpectRefused({"perception.external.timing=wall"}, "must be one of modelled, measured");
  ExpectRefused({"perception.external.command=python3"}, "expected a list of words");
  ExpectRefused({"perception.external.command=[]"}, "perception.external.command");
  ExpectRefused({"perception.external.command=[no_such_stack_xyz, --go]"},
                "key 'perception.external.command[0]': no executable 'no_such_stack_xyz' on PATH");
  ExpectRefused({"perception.external.command=[tools/dut/missing.py]"},
                "no executable 'tools/dut/missing.py' in " + SourceDir());
  ExpectRefused({"perception.external.working_dir=/no/such/folder"}, "no such folder");
  ExpectRefused({"perception.external.timeout_ms=0"}, "perception.external.timeout_ms");
  ExpectRefused({"perception.external.startup_timeout_ms=-5"},
                "perception.external.startup_timeout_ms");
}

// The reference client with the shipped model against the same model in process: the same
// OpenCV 4.6 library runs under both (python3-opencv and libopencv-dev), so the boxes agree
// exactly here; the tolerance stated in docs/dut_protocol.md (equal Ptrig, Err within 1 mm) is
// for other builds.
TEST(DutRunTest, ThePythonOnnxClientTriggersAsTheSameModelInProcessRunAfterRun) {
  const bench::BenchRunResult ext = bench::RunBench(Load(ExternalScene(), kShort));
  const bench::BenchRunResult again = bench::RunBench(Load(ExternalScene(), kShort));
  const bench::BenchRunResult in = bench::RunBench(Load(
      SourceDir() + "/scenes/tube_bench.yaml", With(kShort, {"perception.detector.kind=onnx"})));
  EXPECT_EQ(ext.stack, "external:onnx_detections.py");
  EXPECT_EQ(ext.summary.total, 3);
  EXPECT_EQ(ext.summary.ptrig, in.summary.ptrig);
  EXPECT_EQ(ext.summary.measured, in.summary.measured);
  EXPECT_NEAR(ext.summary.err_mean_m, in.summary.err_mean_m, 0.001);
  EXPECT_EQ(ext.summary.false_triggers, in.summary.false_triggers);
  EXPECT_EQ(TargetsCsv(ext), TargetsCsv(in));  // here: exactly
  EXPECT_EQ(DetectionsCsv(ext.detections), DetectionsCsv(in.detections));
  // Deterministic with modelled timing: the same seed, the same bytes.
  EXPECT_EQ(TargetsCsv(ext), TargetsCsv(again));
  EXPECT_EQ(TracksCsv(ext.tracks), TracksCsv(again.tracks));
  EXPECT_DOUBLE_EQ(ext.summary.ptrig, 1.0);
}

TEST(DutRunTest, AnEventsModeStackIsScoredAgainstTheLaser) {
  const bench::TubeBenchConfig config = Load(EventsScene(), kShort);
  const bench::BenchRunResult r = bench::RunBench(config);
  const bench::RunSummary& s = r.summary;
  EXPECT_EQ(r.stack, "external:line_crossing_events.py");
  EXPECT_FALSE(s.tracks_scored);
  EXPECT_EQ(s.total, 3);
  EXPECT_EQ(s.triggered, 3);
  EXPECT_EQ(s.measured, 3);
  EXPECT_EQ(s.false_triggers, 0);
  EXPECT_GT(s.err_mean_m, 0.0);
  EXPECT_LT(s.err_mean_m, 0.01);
  EXPECT_EQ(s.calibration_targets, 1);
  EXPECT_GT(s.calibration_latency_s, 0.0);
  EXPECT_LT(s.calibration_latency_s, 0.1);
  EXPECT_EQ(r.pta.size(), 6u);  // three pulses
  for (const bench::TargetRecord& t : r.targets) {
    EXPECT_TRUE(t.triggered) << t.id;
    EXPECT_GT(t.pta_rise, t.laser_rise) << t.id;  // after the device's latency
    EXPECT_NEAR(t.l2_m, 0.07, 0.02) << t.id;
  }
  EXPECT_TRUE(r.tracks.empty());
  EXPECT_TRUE(r.detections.empty());
  // The client's own wall time per answered frame is measured (and reported, not scored).
  EXPECT_EQ(static_cast<std::int64_t>(r.client_wall_ms.size()), s.frames - s.frames_dropped);
  for (double ms : r.client_wall_ms) EXPECT_GT(ms, 0.0);
  const std::string summary = SummaryJson(r, config);
  EXPECT_NE(summary.find("\"external_wall_ms\": {"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"mota\": null"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"external_mode\": \"events\""), std::string::npos) << summary;
}

TEST(DutScoringTest, SignalPulsesAndTriggersGoToTheNearestTargetTheRestAreFalse) {
  const auto ms = [](double v) { return static_cast<SimTime>(v * 1e6); };
  std::vector<sim::TargetTruth> truth(3);
  for (int i = 0; i < 3; ++i) {
    truth[i].id = i + 1;
    truth[i].diameter = 0.1;
    truth[i].lead_cross_time = ms(1000 + 3000 * i);
    truth[i].trail_cross_time = ms(1200 + 3000 * i);
  }
  truth[2].lead_cross_time = truth[2].trail_cross_time = -1;  // never reached the beams
  bench::PassSignals s;
  s.end = ms(10000);
  s.encoder = {{0, 0.5}};
  s.laser = {{ms(1005), true}, {ms(1205), false}, {ms(4005), true}, {ms(4205), false}};
  // Target 1: two pulses (a flicker) make one from 1040 to 1260; target 2: none.
  s.pta = {{ms(1040), true},  {ms(1100), false}, {ms(1110), true},
           {ms(1260), false}, {ms(7000), true},  {ms(7100), false}};  // far from any laser pulse
  const Eigen::Vector2d at(424.0, 240.0);
  s.triggers = {{ms(1150), 7, at}, {ms(1160), 7, at}, {ms(4100), 9, at}, {ms(8000), 1, at}};
  int false_triggers = -1;
  const std::vector<bench::TargetRecord> r = bench::ScoreTargetsBySignal(truth, s, &false_triggers);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].pta_rise, ms(1040));
  EXPECT_EQ(r[0].pta_fall, ms(1260));
  EXPECT_TRUE(r[0].measured);
  EXPECT_NEAR(r[0].l1_m, 0.1, 1e-9);
  EXPECT_NEAR(r[0].l2_m, 0.11, 1e-9);
  EXPECT_NEAR(r[0].err_m, 0.005, 1e-9);
  EXPECT_EQ(r[0].trigger_time, ms(1150));
  EXPECT_EQ(r[0].track_id, -1);
  EXPECT_TRUE(r[1].triggered);
  EXPECT_FALSE(r[1].measured);  // no PTA pulse near its laser pulse
  EXPECT_FALSE(r[2].passed);
  EXPECT_FALSE(r[2].triggered);
  EXPECT_EQ(false_triggers, 2);  // target 1's second trigger and the one at 8 s
}

TEST(DutScoringTest, MeasuredTimingKeepsTheDeviceBusyForTheClientsWallTime) {
  bench::EdgeDevice device(bench::EdgeDeviceConfig{}, 1);
  EXPECT_TRUE(device.Idle(0));
  EXPECT_EQ(device.Complete(1'000'000'000, 50.0), 1'050'000'000);
  EXPECT_FALSE(device.Idle(1'033'333'333));  // the next frame: still busy
  EXPECT_TRUE(device.Idle(1'066'666'667));
}

// The device refuses an invalid config as a bug of its caller (the loader validates first).
TEST(DutScoringTest, AnInvalidDeviceConfigIsRefusedAsABug) {
  bench::EdgeDeviceConfig c;
  c.jitter_ms = 3.0 * c.latency_ms;  // at most twice the latency
  const std::string what = silbench::testing::RefusedAsBug([&] { bench::EdgeDevice device(c, 1); });
  EXPECT_EQ(what.rfind("invalid EdgeDeviceConfig: jitter_ms:", 0), 0u) << what;
}

TEST(DutRunTest, ACrashingClientLeavesAnIncompleteFolderNamingTheFrame) {
  const std::string base = silbench::testing::ScratchDir("dut_incomplete");
  const std::string out = base + "/run";
  std::string log;
  const int code = silbench::testing::RunCapturing(
      std::string(SILBENCH_CLI) + " run " + ExternalScene() +
          " --set 'perception.external.command=[" + SILBENCH_PYTHON +
          ", tests/dut/fault_client.py, --fault, crash, --at, 40]' --out " + out,
      "dut_incomplete.log", &log);
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("(calibration pass), frame 40"), std::string::npos) << log;
  EXPECT_NE(log.find("exited with code 3"), std::string::npos) << log;
  EXPECT_NE(log.find("fault_client: crashing on frame 40"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::string incomplete = ReadText(out + ".incomplete/INCOMPLETE");
  EXPECT_NE(incomplete.find("this run did not finish"), std::string::npos) << incomplete;
  EXPECT_NE(incomplete.find("frame 40"), std::string::npos) << incomplete;
  const std::string frames = ReadText(out + ".incomplete/frames.csv");
  EXPECT_GT(std::count(frames.begin(), frames.end(), '\n'), 30) << frames;
  EXPECT_FALSE(std::filesystem::exists(out + ".incomplete/summary.json"));
}

TEST(DutRunTest, SweepWorkersEachStartTheirOwnClientAndAgreeWithOneWorker) {
  const std::string exp = SourceDir() + "/tests/data/sweeps/tiny_external.yaml";
  const std::string base = silbench::testing::ScratchDir("dut_sweep");
  std::string log;
  for (const char* jobs : {"1", "2"}) {
    ASSERT_EQ(
        silbench::testing::RunCapturing(std::string(SILBENCH_CLI) + " sweep " + exp + " --out " +
                                            base + "/j" + jobs + " --jobs " + jobs,
                                        "dut_sweep.log", &log),
        0)
        << log;
  }
  const std::string one = ReadText(base + "/j1/results.csv");
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, ReadText(base + "/j2/results.csv"));
  // Two cells; no tracks, so the tracking columns (the last eight) are empty.
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 3) << one;
  EXPECT_NE(one.find(",,,,,,,\n"), std::string::npos) << one;
}

}  // namespace
}  // namespace silbench::experiments
