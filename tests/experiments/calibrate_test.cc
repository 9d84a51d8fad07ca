// silbench calibrate: a replay of recorded passes gives what a full run gives; the optimiser
// recovers error-model values from a reference table the test makes with the emulator itself;
// calibrated.yaml, read back by --set-file, reproduces the calibrated cells; bad input exits 2.
#include "silbench/experiments/calibrate/calibrate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/core/errors.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kTinyCalibrate = SourceDir() + "/tests/data/sweeps/tiny_calibrate.yaml";
constexpr const char* kModel = "perception.detector.error_model.";

std::string Key(const char* name) { return std::string(kModel) + name; }

int Cli(const std::string& args, std::string* output) {
  return silbench::testing::RunCapturing(std::string(SILBENCH_CLI) + " " + args,
                                         "calibrate_last_" + std::to_string(::getpid()) + ".log",
                                         output);
}

void ExpectSameRun(const bench::BenchRunResult& a, const bench::BenchRunResult& b) {
  EXPECT_EQ(a.summary.triggered, b.summary.triggered);
  EXPECT_EQ(a.summary.total, b.summary.total);
  EXPECT_EQ(a.summary.measured, b.summary.measured);
  EXPECT_EQ(a.summary.err_mean_m, b.summary.err_mean_m);
  EXPECT_EQ(a.summary.t_mean_s, b.summary.t_mean_s);
  EXPECT_EQ(a.summary.centre_offset_mean_m, b.summary.centre_offset_mean_m);
  EXPECT_EQ(a.summary.calibration_latency_s, b.summary.calibration_latency_s);
  EXPECT_EQ(a.summary.false_triggers, b.summary.false_triggers);
  EXPECT_EQ(a.summary.frames, b.summary.frames);
  EXPECT_EQ(a.summary.mota, b.summary.mota);
  EXPECT_EQ(a.summary.hota, b.summary.hota);
  ASSERT_EQ(a.targets.size(), b.targets.size());
  for (std::size_t i = 0; i < a.targets.size(); ++i) {
    EXPECT_EQ(a.targets[i].err_m, b.targets[i].err_m) << i;
    EXPECT_EQ(a.targets[i].pta_rise, b.targets[i].pta_rise) << i;
  }
  ASSERT_EQ(a.detections.size(), b.detections.size());
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (std::size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].track.kalman_box.x0, b.tracks[i].track.kalman_box.x0) << i;
  }
}

TEST(CalibrateTest, ReplayOfARecordingGivesWhatAFullRunGives) {
  const Experiment e = LoadExperiment(kTinyCalibrate);
  const ExperimentCell& cell = e.cells.at(1);  // 7 cm at 0.9 m/s: blur, so the blur terms act
  bench::BenchRecording rec;
  const bench::BenchRunResult plain = bench::RunBench(ConfigForCell(e, cell, false), {}, &rec);
  ASSERT_GT(plain.summary.measured, 0);
  ExpectSameRun(bench::ReplayBench(ConfigForCell(e, cell, false), rec), plain);
  // Another error model, tracker and trigger box: the replay is the full run of that config.
  const std::vector<std::string> other = {Key("enabled=true"),
                                          Key("bias_x=-0.2"),
                                          Key("blur_bias_x=0.01"),
                                          Key("noise_x=0.03"),
                                          Key("miss_per_blur_px=0.05"),
                                          Key("false_positives=0.3"),
                                          "perception.tracker.track_buffer=10",
                                          "perception.trigger.box=detection"};
  const bench::TubeBenchConfig changed = ConfigForCell(e, cell, false, other);
  const bench::BenchRunResult full = bench::RunBench(changed);
  const bench::BenchRunResult replay = bench::ReplayBench(changed, rec);
  ExpectSameRun(replay, full);
  EXPECT_NE(full.summary.err_mean_m, plain.summary.err_mean_m);  // the model acted
}

// The reference table of the tiny experiment's cells as the emulator gives them with the
// overrides of `truth_file` (a sweep's results.csv, rewritten in the reference layout).
std::string MakeReference(const std::string& truth_file, const std::string& dir) {
  std::string out;
  EXPECT_EQ(Cli("sweep " + kTinyCalibrate + " --set-file " + truth_file + " --out " + dir +
                    "/truth --jobs 2",
                &out),
            0)
      << out;
  std::ifstream in(dir + "/truth/results.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) header.push_back(f);
  auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::ostringstream csv;
  csv << "d_cm,v_mps,triggered,total,ptrig_pct,err_cm,t_ms\n";
  while (std::getline(in, line)) {
    std::vector<std::string> v;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) v.push_back(f);
    char row[200];
    std::snprintf(row, sizeof row, "%g,%g,%s,%s,%.10g,%.10g,%.10g\n",
                  100 * std::stod(v[col("d_m")]), std::stod(v[col("v_mps")]),
                  v[col("triggered")].c_str(), v[col("total")].c_str(),
                  100 * std::stod(v[col("ptrig")]), 100 * std::stod(v[col("err_mean_m")]),
                  1000 * std::stod(v[col("t_mean_s")]));
    csv << row;
  }
  const std::string path = dir + "/reference.csv";
  std::ofstream(path) << csv.str();
  return path;
}

TEST(CalibrateTest, RecoversKnownErrorModelValuesAndItsFileReproducesTheFit) {
  const std::string dir = ScratchDir("calibrate_recover_" + std::to_string(::getpid()));
  const std::string truth = dir + "/truth.yaml";
  std::ofstream(truth) << "set:\n  " << Key("enabled") << ": true\n  " << Key("bias_x")
                       << ": -0.15\n  " << Key("blur_bias_x") << ": 0.02\n";
  const std::string reference = MakeReference(truth, dir);
  const std::string cal = dir + "/cal";
  const std::string args = "calibrate " + kTinyCalibrate + " --reference " + reference + " --fit " +
                           Key("bias_x=-0.4:0.2") + "," + Key("blur_bias_x=-0.05:0.05") +
                           " --max-evals 200 --bootstrap 2 --jobs 2 --out " + cal;
  std::string out;
  ASSERT_EQ(Cli(args, &out), 0) << out;
  const json fit = json::parse(std::ifstream(cal + "/fit.json"));
  EXPECT_EQ(fit["mode"], "replay");
  EXPECT_GT(fit["objective_uncalibrated"].get<double>(), 1.0);
  // Err moves in steps of a frame's travel: the objective is a staircase, zero on a plateau
  // around the truth, and the fit lands on it or on a step beside it. The truth is recovered
  // to within the steps' width.
  EXPECT_LT(fit["objective"].get<double>(), 0.01 * fit["objective_uncalibrated"].get<double>());
  EXPECT_NEAR(fit["fitted"][0]["value"].get<double>(), -0.15, 0.03);
  EXPECT_NEAR(fit["fitted"][1]["value"].get<double>(), 0.02, 0.015);
  for (const char* f : {"calibrated.yaml", "cells.csv", "loo.csv", "bootstrap.csv", "history.csv",
                        "report.html", "plots/err_vs_v.png", "plots/convergence.png"}) {
    EXPECT_TRUE(fs::exists(cal + "/" + f)) << f;
  }
  EXPECT_EQ(fit["criteria"]["err_within_30pct"], 4);
  ASSERT_EQ(fit["cells"].size(), 4u);
  // A sweep of the experiment with calibrated.yaml gives the calibrated cells.
  ASSERT_EQ(Cli("sweep " + kTinyCalibrate + " --set-file " + cal + "/calibrated.yaml --out " + dir +
                    "/sweep --jobs 2",
                &out),
            0)
      << out;
  const Experiment e = LoadExperiment(kTinyCalibrate);
  for (std::size_t i = 0; i < e.cells.size(); ++i) {
    const json cell =
        json::parse(std::ifstream(dir + "/sweep/cells/" + e.cells[i].slug + "/cell.json"));
    const json& c = fit["cells"][i]["calibrated"];
    EXPECT_DOUBLE_EQ(cell["summary"]["err_mean_m"].get<double>() * 100.0, c["err_cm"].get<double>())
        << e.cells[i].key;
    EXPECT_EQ(cell["summary"]["triggered"], c["triggered"]) << e.cells[i].key;
  }
  // Run again on the same folder: the recordings are reused and the outputs are the same bytes.
  const std::string first = silbench::testing::ReadText(cal + "/fit.json");
  ASSERT_EQ(Cli(args, &out), 0) << out;
  EXPECT_EQ(silbench::testing::ReadText(cal + "/fit.json"), first);
}

// A key that acts before the detector (the edge device's jitter decides which frames are
// processed): every evaluation runs the cells, and a rerun takes them from evaluations.csv.
TEST(CalibrateTest, KeysBeforeTheDetectorRunEveryEvaluationAndResumeFromTheCache) {
  const std::string dir = ScratchDir("calibrate_simulate_" + std::to_string(::getpid()));
  const std::string reference = dir + "/reference.csv";
  std::ofstream(reference) << "d_cm,v_mps,triggered,total,ptrig_pct,err_cm,t_ms\n"
                              "7,0.3,4,4,100,0.5,17\n7,0.9,4,4,100,0.6,7\n"
                              "10,0.3,4,4,100,0.8,27\n10,0.9,4,4,100,0.9,10\n";
  const std::string args = "calibrate " + kTinyCalibrate + " --reference " + reference +
                           " --fit perception.device.jitter_ms=0:8 --max-evals 3 --bootstrap 1"
                           " --quick --jobs 2 --out " +
                           dir + "/cal";
  std::string out;
  ASSERT_EQ(Cli(args, &out), 0) << out;
  const json fit = json::parse(std::ifstream(dir + "/cal/fit.json"));
  EXPECT_EQ(fit["mode"], "simulate");
  EXPECT_FALSE(fs::exists(dir + "/cal/recordings/" + LoadExperiment(kTinyCalibrate).cells[0].slug +
                          ".cbor"));
  const std::string cache = silbench::testing::ReadText(dir + "/cal/evaluations.csv");
  EXPECT_EQ(std::count(cache.begin(), cache.end(), '\n'), 4 * (fit["evaluations"].get<int>() + 1));
  // The rerun finds every evaluation in the cache: no new lines, the same outputs.
  ASSERT_EQ(Cli(args, &out), 0) << out;
  EXPECT_EQ(silbench::testing::ReadText(dir + "/cal/evaluations.csv"), cache);
  EXPECT_EQ(json::parse(std::ifstream(dir + "/cal/fit.json")), fit);
}

TEST(CalibrateTest, FitKeysNeedAKnownRangeOrAValidOne) {
  EXPECT_EQ(ParseFitKey(Key("miss")).hi, 1.0);
  EXPECT_EQ(ParseFitKey("device.jitter_ms=0:5").hi, 5.0);
  EXPECT_THROW(ParseFitKey("device.jitter_ms"), InputError);  // no default range
  EXPECT_THROW(ParseFitKey(Key("miss=0.5:0.1")), InputError);
  EXPECT_THROW(ParseFitKey(Key("miss=a:b")), InputError);
  EXPECT_TRUE(ActsAfterDetector(Key("bias_x")));
  EXPECT_TRUE(ActsAfterDetector("perception.tracker.track_thresh"));
  EXPECT_FALSE(ActsAfterDetector("perception.detector.min_area_px"));
  EXPECT_FALSE(ActsAfterDetector("camera.gain"));
}

TEST(CalibrateTest, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = ScratchDir("calibrate_bad_" + std::to_string(::getpid()));
  std::string out;
  const std::string tiny = SourceDir() + "/tests/data/sweeps/tiny.yaml";
  // The Table 5 reference has 0.3 m/s rows; the tiny sweep has no such cell.
  EXPECT_EQ(Cli("calibrate " + tiny + " --fit " + Key("bias_x") + " --out " + dir + "/a", &out), 2);
  EXPECT_NE(out.find("matches no cell"), std::string::npos) << out;
  EXPECT_EQ(
      Cli("calibrate " + kTinyCalibrate + " --fit " + Key("bias_x") + " --out " + dir + "/b", &out),
      2);
  EXPECT_NE(out.find("names no reference"), std::string::npos) << out;
  const std::string ref = SourceDir() + "/experiments/reference/trunk_seek_table5.csv";
  const std::string t5 = SourceDir() + "/experiments/table5.yaml";
  EXPECT_EQ(
      Cli("calibrate " + t5 + " --fit " + Key("bias_x=-0.9:0") + " --out " + dir + "/c", &out), 2);
  EXPECT_NE(out.find("bias_x"), std::string::npos) << out;
  EXPECT_NE(out.find("-0.5"), std::string::npos) << out;  // the allowed range
  EXPECT_EQ(Cli("calibrate " + t5 + " --fit belt.speed=0.1:0.5 --out " + dir + "/d", &out), 2);
  EXPECT_NE(out.find("grid key"), std::string::npos) << out;
  EXPECT_EQ(
      Cli("calibrate " + t5 + " --fit " + Key("bias_x") + " --bootstrap -1 --out " + dir + "/e",
          &out),
      2);
  for (const char* d : {"a", "b", "c", "d", "e"}) EXPECT_FALSE(fs::exists(dir + "/" + d)) << d;
  (void)ref;
}

TEST(SetFileTest, ErrorsNameTheFileKeyAndLine) {
  const std::string dir = ScratchDir("set_file_" + std::to_string(::getpid()));
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  bench::SceneLoadOptions load;
  bench::AddSetFile(
      write("ok.yaml", "# fitted\nset:\n  belt.speed: 0.4\n  camera.distortion: [0, 0, 0, 0, 0]\n"),
      &load);
  const bench::TubeBenchConfig c = bench::LoadScene(silbench::testing::BenchScene(), load);
  EXPECT_DOUBLE_EQ(c.rig.world.belt.speed, 0.4);
  auto error_of = [&](const std::string& name, const std::string& text) -> InputError {
    try {
      bench::SceneLoadOptions o;
      bench::AddSetFile(write(name, text), &o);
      (void)bench::LoadScene(silbench::testing::BenchScene(), o);
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << name << " was accepted";
    return InputError("", "", 0, "");
  };
  const InputError range =
      error_of("range.yaml", "set:\n  belt.speed: 0.4\n  beam_sensor.jitter_ms: -3\n");
  EXPECT_EQ(range.file(), dir + "/range.yaml");
  EXPECT_EQ(range.line(), 3);
  const InputError nested = error_of("nested.yaml", "set:\n  camera: {gain: 2}\n");
  EXPECT_EQ(nested.line(), 2);
  const InputError twice = error_of("twice.yaml", "set:\n  belt.speed: 0.4\n  belt.speed: 0.5\n");
  EXPECT_EQ(twice.line(), 3);
  const InputError other = error_of("other.yaml", "sett:\n  belt.speed: 0.4\n");
  EXPECT_EQ(other.key(), "sett");
}

// The committed Table 5 calibration is a set-file the default bench accepts (a renamed or
// narrowed error-model key would break every user who starts from it).
TEST(SetFileTest, TheCommittedTable5CalibrationLoads) {
  bench::SceneLoadOptions load;
  bench::AddSetFile(
      silbench::testing::SourceDir() + "/experiments/calibration/trunk_seek_table5/calibrated.yaml",
      &load);
  const bench::TubeBenchConfig c = bench::LoadScene(silbench::testing::BenchScene(), load);
  const auto& m = c.pipeline.detector.error_model;
  EXPECT_TRUE(m.enabled);
  EXPECT_GT(m.bias_x, 0.0);
  EXPECT_GT(m.score_per_blur_px, 0.0);
}

}  // namespace
}  // namespace silbench::experiments
