// The parts of silbench calibrate (calibrate/calibrate.h): the cells matched to the reference
// and the run (calibrate.cc), the recordings of the cells (calibrate_record.cc), the evaluators
// (replay or full runs: calibrate_evaluators.cc), the fits and the outputs.
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/experiments/calibrate/calibrate.h"

namespace silbench::experiments {

// One reference row and the experiment cell it describes.
struct MatchedCell {
  const ExperimentCell* cell = nullptr;
  ReferenceRow ref;
};

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0);  // seconds
std::string Exact(double v);         // %.17g: the exact double
std::string Duration(double s);      // "2m05s", "42s"

// The recording of a cell: recordings/<slug>.cbor in the output folder `dir`.
std::string RecordingPath(const std::string& dir, const ExperimentCell& cell);

// Records the cells that have no recording yet, on the worker processes.
void RecordCells(const Experiment& e, const CalibrateOptions& o,
                 const std::vector<MatchedCell>& cells, std::ostream& log);

// The matched cells whose recording is not there yet.
std::vector<const MatchedCell*> Unrecorded(const CalibrateOptions& o,
                                           const std::vector<MatchedCell>& cells);

// Candidate values of the fitted keys -> the matched cells' scores. Every result is kept, so an
// evaluation is never repeated and refits can look back at what was evaluated.
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  const std::vector<CellScore>& Evaluate(const std::vector<double>& x);
  struct Point {
    std::vector<double> x;
    std::vector<CellScore> scores;
  };
  const std::vector<Point>& history() const { return history_; }
  int evaluations() const { return static_cast<int>(history_.size()); }
  // The cells with the fixed overrides only: the bench before calibration.
  virtual std::vector<CellScore> Uncalibrated() = 0;

 protected:
  virtual std::vector<CellScore> Compute(const std::vector<double>& x) = 0;

 private:
  std::map<std::vector<double>, std::size_t> index_;
  std::vector<Point> history_;
};

// The overrides of one evaluation: the fixed ones, the error model switched on when one of its
// keys is fitted, then the fitted keys at `x` (%.17g: the exact doubles).
std::vector<std::string> EvaluationOverrides(const CalibrateOptions& o,
                                             const std::vector<double>& x);

CellScore ScoreOf(const bench::RunSummary& s);

// Replays the recorded passes (all fitted keys act after the detector).
std::unique_ptr<Evaluator> MakeReplayEvaluator(const Experiment& e, const CalibrateOptions& o,
                                               const std::vector<MatchedCell>& cells,
                                               std::vector<bench::BenchRecording> recordings);
// Runs every cell on the worker processes; evaluations are appended to `cache_path` and read back
// from it on resume.
std::unique_ptr<Evaluator> MakeSimulateEvaluator(const Experiment& e, const CalibrateOptions& o,
                                                 const std::vector<MatchedCell>& cells,
                                                 const std::string& cache_path);

// The objective over the cells, each weighted (bootstrap multiplicities; 0 leaves a cell out).
double Objective(const std::vector<MatchedCell>& cells, const std::vector<CellScore>& scores,
                 const std::vector<double>& weights);

struct FitResult {
  std::vector<double> x;
  double objective = 0.0;
  int evaluations = 0;  // of this fit
};

using FitProgress = std::function<void(int evals_in_fit, double best)>;

// The main fit from `start` (the bench's own values, clamped into the ranges): box_search.h
// SearchBox on the objective, its Err terms' share for the staged search's first stage.
FitResult FitGlobal(Evaluator& ev, const std::vector<FitKey>& keys,
                    const std::vector<MatchedCell>& cells, const std::vector<double>& weights,
                    int max_evals, const FitProgress& progress, const std::vector<double>& start,
                    FitSearch search);
// A refit from `start` (Sbplx only), or, with `from_history`, the best point evaluated so far
// under these weights (no new evaluations: full runs are too dear to refit).
FitResult Refit(Evaluator& ev, const std::vector<FitKey>& keys,
                const std::vector<MatchedCell>& cells, const std::vector<double>& weights,
                const std::vector<double>& start, int max_evals, bool from_history);

// Everything the outputs show.
struct CalibrationResults {
  std::vector<MatchedCell> cells;
  std::vector<CellScore> uncalibrated, calibrated, loo;  // loo[i]: cell i by a fit without it
  std::vector<std::vector<double>> loo_x;
  FitResult fit;
  double objective_uncalibrated = 0.0;
  std::vector<std::vector<double>> bootstrap_x;
  std::vector<std::pair<int, double>> history;  // main fit: evaluation -> objective
  bool replayed = false;
  int total_evaluations = 0;
};

// report.html from fit.json's content (calibrate_html.cc).
std::string CalibrationReportHtml(const Experiment& e, const CalibrateOptions& o,
                                  const CalibrationResults& r, const nlohmann::ordered_json& fit);

// Writes calibrated.yaml, fit.json, cells.csv, loo.csv, bootstrap.csv, history.csv,
// plots/*.png and report.html into `dir` (each file atomically).
void WriteCalibrationOutputs(const Experiment& e, const CalibrateOptions& o,
                             const CalibrationResults& r, const std::string& dir);

}  // namespace silbench::experiments
