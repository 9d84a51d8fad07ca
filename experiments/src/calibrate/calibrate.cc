// silbench calibrate: the cells matched to the reference, the output folder, and the run that
// ties the recordings (calibrate_record.cc), the evaluators (calibrate_evaluators.cc), the fits
// (calibrate_fit.cc) and the outputs (calibrate_report.cc) together.
#include "silbench/experiments/calibrate/calibrate.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibrate/calibrate_internal.h"
#include "calibrate/recording_io.h"
#include "silbench/core/errors.h"
#include "silbench/core/parse.h"
#include "silbench/core/random.h"
#include "silbench/experiments/build_info.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/progress_line.h"

namespace silbench::experiments {

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Duration(double s) {
  char buf[32];
  if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60),
                  static_cast<int>(std::fmod(s, 60)));
  } else {
    std::snprintf(buf, sizeof buf, "%ds", static_cast<int>(s));
  }
  return buf;
}

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr const char* kErrorModel = "perception.detector.error_model.";

// The reference rows, each matched to the one cell of its diameter and speed.
std::vector<MatchedCell> MatchCells(const Experiment& e, const std::vector<ReferenceRow>& rows,
                                    const std::string& ref_path, bool quick) {
  if (!e.variants.empty()) {
    throw InputError(e.path, "variants", 0,
                     "calibrate fits one bench; an experiment with variants runs several");
  }
  if (e.repeats != 1) {
    throw InputError(e.path, "repeats", 0, "calibrate needs repeats: 1 (one cell per row)");
  }
  if (rows.empty()) throw InputError(ref_path, "", 0, "the reference table has no rows");
  std::vector<std::pair<double, double>> dv;
  for (const ExperimentCell& c : e.cells) {
    const bench::TubeBenchConfig config = ConfigForCell(e, c, quick);
    dv.emplace_back(config.rig.world.targets.tube.diameter, config.rig.world.belt.speed);
  }
  std::vector<MatchedCell> cells;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ReferenceRow& row = rows[r];
    const ExperimentCell* found = nullptr;
    for (std::size_t i = 0; i < e.cells.size(); ++i) {
      if (std::abs(100.0 * dv[i].first - row.d_cm) < 1e-6 &&
          std::abs(dv[i].second - row.v_mps) < 1e-9) {
        found = &e.cells[i];
      }
    }
    if (!found) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "row %zu (d_cm %g, v_mps %g) matches no cell of %s", r + 1,
                    row.d_cm, row.v_mps, e.path.c_str());
      throw InputError(ref_path, "d_cm", 0, buf);
    }
    cells.push_back({found, row});
  }
  return cells;
}

// What the folder's recordings and cached runs depend on (the fitted keys and the reference do
// not: a new fit on the same folder reuses them and rewrites the outputs).
json Fingerprint(const Experiment& e, const CalibrateOptions& o) {
  json j;
  j["format"] = "silbench-calibration-1";
  j["experiment"] = e.name;
  j["experiment_sha256"] = io::Sha256Hex(e.text);
  j["scene_sha256"] = io::Sha256Hex(io::ReadFile(e.scene_path));
  json fixed = json::array();
  for (const ExperimentParam& p : e.fixed) {
    if (!p.file.empty()) fixed.push_back(p.key + "=" + p.value);
  }
  for (const std::string& s : o.set) fixed.push_back(s);
  j["set"] = fixed;
  j["quick"] = o.quick;
  j["targets_per_cell"] = o.quick ? e.quick_targets : e.targets;
  j["build"] = BuildGitCommit();
  return j;
}

// A new or empty folder gets calibration.json; one that holds this calibration is resumed.
void PrepareDir(const std::string& dir, const json& fingerprint) {
  const std::string text = fingerprint.dump(2) + "\n";
  const fs::path file = fs::path(dir) / "calibration.json";
  std::error_code ec;
  if (fs::exists(file, ec)) {
    if (io::ReadFile(file.string()) != text) {
      throw InputError("--out", "--out", 0,
                       dir +
                           " holds the runs of another experiment, scene, --set, --quick or "
                           "build (see its calibration.json): use a new folder");
    }
    return;
  }
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec))) {
    throw InputError("--out", "--out", 0, dir + " exists and is not an empty folder");
  }
  fs::create_directories(fs::path(dir) / "recordings");
  io::WriteFileAtomic(file.string(), text);
}

std::vector<double> BootstrapWeights(std::size_t n, int b) {
  std::vector<double> w(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint64_t r =
        StreamSeed(1, 0x626f6f74 /* "boot" */, static_cast<std::uint64_t>(b) * n + j);
    w[r % n] += 1.0;
  }
  return w;
}

void CheckFitKeys(const Experiment& e, const CalibrateOptions& o) {
  if (o.fit.empty()) throw InputError("--fit", "--fit", 0, "name at least one key to fit");
  for (std::size_t i = 0; i < o.fit.size(); ++i) {
    const FitKey& k = o.fit[i];
    for (std::size_t j = 0; j < i; ++j) {
      if (o.fit[j].key == k.key) throw InputError("--fit", k.key, 0, "named twice");
    }
    if (std::find(e.grid_keys.begin(), e.grid_keys.end(), k.key) != e.grid_keys.end()) {
      throw InputError("--fit", k.key, 0, "is a grid key of " + e.path + ": it cannot be fitted");
    }
  }
  // Both ends of every range must be values the scene accepts.
  for (const double end : {0.0, 1.0}) {
    std::vector<double> x;
    for (const FitKey& k : o.fit) x.push_back(k.lo + end * (k.hi - k.lo));
    try {
      (void)ConfigForCell(e, e.cells.front(), o.quick, EvaluationOverrides(o, x));
    } catch (const InputError& ex) {
      throw InputError("--fit", ex.key(), 0,
                       "the range reaches a value the scene rejects: " + ex.message());
    }
  }
}

}  // namespace

const std::vector<FitKey>& DefaultFitRanges() {
  static const std::vector<FitKey> keys = [] {
    std::vector<FitKey> k;
    for (const char* name : {"bias_x0", "bias_x1", "bias_y0", "bias_y1"}) {
      k.push_back({std::string(kErrorModel) + name, -0.5, 0.5});
    }
    k.push_back({std::string(kErrorModel) + "bias_x", -0.5, 1.0});
    k.push_back({std::string(kErrorModel) + "bias_px", -30.0, 30.0});
    k.push_back({std::string(kErrorModel) + "blur_bias_x", -0.2, 0.2});
    for (const char* name : {"score", "score_per_blur_px"})
      k.push_back({std::string(kErrorModel) + name, 0.0, 1.0});
    k.push_back({std::string(kErrorModel) + "score_noise", 0.0, 0.5});
    k.push_back({std::string(kErrorModel) + "score_drift", 0.0, 0.5});
    k.push_back({std::string(kErrorModel) + "score_drift_s", 0.01, 10.0});
    for (const char* name : {"noise_x", "noise_y"})
      k.push_back({std::string(kErrorModel) + name, 0.0, 0.5});
    k.push_back({std::string(kErrorModel) + "noise_px", 0.0, 50.0});
    for (const char* name : {"miss", "miss_per_blur_px", "miss_at_border"}) {
      k.push_back({std::string(kErrorModel) + name, 0.0, 1.0});
    }
    k.push_back({std::string(kErrorModel) + "false_positives", 0.0, 20.0});
    return k;
  }();
  return keys;
}

bool ActsAfterDetector(const std::string& key) {
  for (const char* prefix : {kErrorModel, "perception.tracker.", "perception.trigger."}) {
    if (key.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

FitKey ParseFitKey(const std::string& spec) {
  const auto eq = spec.find('=');
  FitKey k;
  k.key = spec.substr(0, eq);
  if (k.key.empty()) throw InputError("--fit", "--fit", 0, "expected KEY or KEY=LO:HI");
  if (eq == std::string::npos) {
    for (const FitKey& d : DefaultFitRanges()) {
      if (d.key == k.key) return d;
    }
    throw InputError("--fit", k.key, 0,
                     "has no default range; give one as KEY=LO:HI (default ranges: the "
                     "perception.detector.error_model keys)");
  }
  const std::string range = spec.substr(eq + 1);
  const auto colon = range.find(':');
  const std::optional<double> lo =
      colon == std::string::npos ? std::nullopt : ParseDouble(range.substr(0, colon));
  const std::optional<double> hi =
      colon == std::string::npos ? std::nullopt : ParseDouble(range.substr(colon + 1));
  if (!lo || !hi) {
    throw InputError("--fit", k.key, 0,
                     "expected a range LO:HI, e.g. -0.3:0.1, got '" + range + "'");
  }
  k.lo = *lo;
  k.hi = *hi;
  if (!(std::isfinite(k.lo) && std::isfinite(k.hi) && k.lo < k.hi)) {
    throw InputError("--fit", k.key, 0, "the range needs LO < HI, both finite");
  }
  return k;
}

std::vector<std::string> EvaluationOverrides(const CalibrateOptions& o,
                                             const std::vector<double>& x) {
  std::vector<std::string> out = o.set;
  bool error_model = false;
  for (const FitKey& k : o.fit) error_model |= k.key.rfind(kErrorModel, 0) == 0;
  if (error_model) out.push_back(std::string(kErrorModel) + "enabled=true");
  for (std::size_t i = 0; i < o.fit.size(); ++i) out.push_back(o.fit[i].key + "=" + Exact(x[i]));
  return out;
}

namespace {

// Checks the options, matches the cells to the reference table and creates (or resumes) the
// output folder: what every calibration does first.
CalibrationResults Prepare(const Experiment& e, CalibrateOptions& o) {
  const std::string ref_path = o.reference_path.empty() ? e.reference_path : o.reference_path;
  if (ref_path.empty()) {
    throw InputError("--reference", "--reference", 0,
                     e.path + " names no reference table: give --reference TABLE.csv");
  }
  if (o.out_dir.empty()) throw InputError("--out", "--out", 0, "an output folder is required");
  if (o.bootstrap < 0 || o.bootstrap > 1000) {
    throw InputError("--bootstrap", "--bootstrap", 0, "must be 0..1000");
  }
  if (o.max_evals < 0 || o.max_evals > 100000) {
    throw InputError("--max-evals", "--max-evals", 0, "must be 0..100000 (0: the default)");
  }
  const std::vector<ReferenceRow> rows = ReadReferenceTable(ref_path);
  CheckFitKeys(e, o);
  CalibrationResults r;
  r.cells = MatchCells(e, rows, ref_path, o.quick);
  r.replayed = std::all_of(o.fit.begin(), o.fit.end(),
                           [](const FitKey& k) { return ActsAfterDetector(k.key); });
  for (int c : o.cells) {
    const bool matched = std::any_of(r.cells.begin(), r.cells.end(),
                                     [c](const MatchedCell& m) { return m.cell->index == c; });
    if (!matched) {
      throw InputError("--cells", "--cells", 0,
                       "cell " + std::to_string(c) + " is not one matched to the reference table");
    }
  }
  if (o.record_only && !r.replayed) {
    throw InputError("--record-only", "--record-only", 0,
                     "nothing to record: a fitted key acts before the detector, so every "
                     "evaluation runs the cells");
  }
  if (o.max_evals == 0) o.max_evals = static_cast<int>(o.fit.size()) * (r.replayed ? 100 : 20);
  PrepareDir(o.out_dir, Fingerprint(e, o));
  return r;
}

// Where the fit starts: each key's value on the bench as given (the last --set of it, else the
// experiment's `set:`, else the scene file), clamped into its range; the range's centre for a key
// none of them gives as a number.
std::vector<double> StartValues(const Experiment& e, const CalibrateOptions& o) {
  std::vector<double> x;
  YAML::Node scene;
  try {
    scene = YAML::LoadFile(e.scene_path);
  } catch (const YAML::Exception&) {
    // LoadExperiment read it already; a scene that is gone now starts every key at its centre.
  }
  for (const FitKey& k : o.fit) {
    std::optional<double> v;
    for (const ExperimentParam& p : e.fixed) {
      if (p.key == k.key) v = ParseDouble(p.value);
    }
    for (const std::string& kv : o.set) {
      if (kv.rfind(k.key + "=", 0) == 0) v = ParseDouble(kv.substr(k.key.size() + 1));
    }
    if (!v && scene) {
      YAML::Node n = YAML::Clone(scene);
      std::size_t from = 0;
      while (n && n.IsMap()) {
        const std::size_t dot = k.key.find('.', from);
        const YAML::Node& map = n;
        n.reset(map[k.key.substr(from, dot == std::string::npos ? dot : dot - from)]);
        if (dot == std::string::npos) break;
        from = dot + 1;
      }
      if (n && n.IsScalar()) v = ParseDouble(n.Scalar());
    }
    x.push_back(v && std::isfinite(*v) ? std::clamp(*v, k.lo, k.hi) : 0.5 * (k.lo + k.hi));
  }
  return x;
}

}  // namespace

CalibrationPlan PlanCalibration(const Experiment& e, const CalibrateOptions& opts) {
  CalibrateOptions o = opts;
  const CalibrationResults r = Prepare(e, o);
  CalibrationPlan plan;
  plan.replayed = r.replayed;
  plan.cells = static_cast<int>(r.cells.size());
  if (r.replayed) {
    for (const MatchedCell* c : Unrecorded(o, r.cells)) plan.unrecorded.push_back(c->cell->index);
  }
  return plan;
}

CalibrateOutcome RunCalibration(const Experiment& e, const CalibrateOptions& opts,
                                std::ostream& log) {
  const auto t0 = Clock::now();
  CalibrateOptions o = opts;
  CalibrationResults r = Prepare(e, o);
  if (o.record_only) {
    std::vector<MatchedCell> mine;
    for (const MatchedCell& c : r.cells) {
      if (o.cells.empty() || std::count(o.cells.begin(), o.cells.end(), c.cell->index)) {
        mine.push_back(c);
      }
    }
    RecordCells(e, o, mine, log);
    CalibrateOutcome out;
    out.replayed = true;
    out.wall_s = Since(t0);
    return out;
  }
  if (o.require_recordings && r.replayed) {
    const std::vector<const MatchedCell*> missing = Unrecorded(o, r.cells);
    for (const MatchedCell* c : missing) {
      const std::string more = o.describe_missing ? o.describe_missing(*c->cell).text : "";
      log << "cell " << c->cell->index << " (" << c->cell->key << ") has no recording"
          << (more.empty() ? "" : ": " + more) << "\n";
    }
    if (!missing.empty()) {
      throw std::runtime_error(std::to_string(missing.size()) + " of " +
                               std::to_string(r.cells.size()) +
                               " cells have no recording, so nothing was fitted; run the same "
                               "command again to submit only those");
    }
  }

  std::unique_ptr<Evaluator> ev;
  if (r.replayed) {
    RecordCells(e, o, r.cells, log);
    std::vector<bench::BenchRecording> recordings;
    for (const MatchedCell& c : r.cells) {
      const std::string path = RecordingPath(o.out_dir, *c.cell);
      recordings.push_back(DecodeRecording(io::ReadFile(path), path));
    }
    ev = MakeReplayEvaluator(e, o, r.cells, std::move(recordings));
  } else {
    ev = MakeSimulateEvaluator(e, o, r.cells, (fs::path(o.out_dir) / "evaluations.csv").string());
  }
  const std::vector<double> ones(r.cells.size(), 1.0);
  r.uncalibrated = ev->Uncalibrated();
  r.objective_uncalibrated = Objective(r.cells, r.uncalibrated, ones);

  const int refit_evals = std::max(10, o.max_evals / 5);
  const int planned =
      o.max_evals +
      (r.replayed ? (o.bootstrap + static_cast<int>(r.cells.size())) * refit_evals : 0);
  const auto fit0 = Clock::now();
  io::ProgressLine line(o.progress, o.progress_tty);
  auto progress = [&](const char* stage, int done, double best) {
    if (!o.progress) return;
    const int evals = ev->evaluations();
    const double rate = evals / std::max(Since(fit0), 1e-9);
    line.Print(
        "calibrate: %s, %d evaluations, best objective %.4g (uncalibrated %.4g), %s, ~%s left",
        stage, evals, best, r.objective_uncalibrated, Duration(Since(t0)).c_str(),
        Duration(std::max(0, planned - evals) / std::max(rate, 1e-9)).c_str());
    (void)done;
  };
  r.fit = FitGlobal(
      *ev, o.fit, r.cells, ones, o.max_evals,
      [&](int n, double best) {
        r.history.emplace_back(n, best);
        progress("fit", n, best);
      },
      StartValues(e, o), o.search);
  r.calibrated = ev->Evaluate(r.fit.x);
  for (int b = 0; b < o.bootstrap; ++b) {
    const FitResult f = Refit(*ev, o.fit, r.cells, BootstrapWeights(r.cells.size(), b), r.fit.x,
                              refit_evals, !r.replayed);
    r.bootstrap_x.push_back(f.x);
    progress("bootstrap refits", b + 1, r.fit.objective);
  }
  for (std::size_t k = 0; k < r.cells.size(); ++k) {
    std::vector<double> w = ones;
    w[k] = 0.0;
    const FitResult f = Refit(*ev, o.fit, r.cells, w, r.fit.x, refit_evals, !r.replayed);
    r.loo_x.push_back(f.x);
    r.loo.push_back(ev->Evaluate(f.x)[k]);
    progress("leave-one-cell-out refits", static_cast<int>(k) + 1, r.fit.objective);
  }
  line.End();
  r.total_evaluations = ev->evaluations();
  WriteCalibrationOutputs(e, o, r, o.out_dir);

  CalibrateOutcome out;
  out.fitted = r.fit.x;
  out.objective = r.fit.objective;
  out.objective_uncalibrated = r.objective_uncalibrated;
  out.evaluations = r.total_evaluations;
  out.replayed = r.replayed;
  out.wall_s = Since(t0);
  return out;
}

}  // namespace silbench::experiments
