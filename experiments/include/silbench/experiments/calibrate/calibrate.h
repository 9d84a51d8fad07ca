// `silbench calibrate`: fits scene keys of an experiment's bench (the detector error model,
// device jitter, exposure, ...) to a reference table's Ptrig and Err per cell (the paper's Table
// 5 layout), then says how well the fitted bench predicts cells it was not fitted to.
//
// Each evaluation is the experiment's sweep with the candidate values, with the cells' fixed
// seeds (common random numbers: the same tubes, placements and noise draws in every evaluation,
// so the objective changes only through the fitted keys). When every fitted key acts after the
// detector (perception.detector.error_model.*, perception.tracker.*, perception.trigger.*), the
// cells are simulated and rendered once, their detector outputs recorded, and every evaluation
// replays the rest of the loop on the recordings (loop/bench_run.h, ReplayBench: the same bytes
// a full run gives); otherwise every evaluation runs the cells on the worker processes.
//
// Objective: the mean over the reference cells of ((Err - Err_ref) / (0.3 Err_ref))^2 +
// ((Ptrig - Ptrig_ref) / 5 points)^2, i.e. in units of the tolerances the project holds a
// calibration to. Optimiser: from the bench's own values, each key scanned over its range (the
// box terms first, then the confidence and miss terms), then NLopt's Sbplx (Subplex) from several
// starts; deterministic. Uncertainty: refits on bootstrap resamples of the reference cells;
// prediction: leave-one-cell-out refits, each predicting the cell it left out.
//
// Output folder (resumable: the recordings and the evaluations of full runs are kept, the fits are
// deterministic and are redone; a fit of other keys or to another reference on the same folder
// reuses them and rewrites the outputs):
//   calibration.json   what the runs kept here depend on; another experiment, scene, --set,
//                      --quick or build is refused rather than mixed in
//   recordings/<slug>.cbor   each cell's recorded passes (replay mode)
//   evaluations.csv    every evaluation of full runs (simulate mode), reused on resume
//   calibrated.yaml    the fitted values as a --set-file for silbench sweep/run/check
//   fit.json, cells.csv, loo.csv, bootstrap.csv, history.csv, report.html, plots/*.png
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/experiments/sweep/experiment.h"
#include "silbench/experiments/sweep/sweep.h"

namespace silbench::experiments {

struct FitKey {
  std::string key;
  double lo = 0.0, hi = 0.0;
};

// "KEY" (a key with a default range: the detector error model's) or "KEY=LO:HI". InputError
// (key --fit) for a malformed spec, an unknown key without a range, or lo >= hi.
FitKey ParseFitKey(const std::string& spec);
// The keys that have a default range, with it.
const std::vector<FitKey>& DefaultFitRanges();
// Whether a key acts after the detector only (so a fit of it can replay recorded passes).
bool ActsAfterDetector(const std::string& key);

// The main fit's search (box_search.h SearchBox): staged (the box terms, then the others, then
// all from several starts: the default), or DIRECT-L then one local search (the search before).
enum class FitSearch { kStaged, kDirect };

struct CalibrateOptions {
  std::string out_dir;
  std::string reference_path;  // empty: the experiment's `reference`
  std::vector<FitKey> fit;
  std::vector<std::string> set;  // fixed "key=value" overrides for every evaluation
  bool quick = false;            // the experiment's quick_targets per cell
  int jobs = 0;                  // worker processes (recording, full runs); 0: one per core
  int max_evals = 0;             // per main fit; 0: 100 per fitted key (20 in simulate mode)
  int bootstrap = 20;            // refits on resampled cells (0: none)
  FitSearch search = FitSearch::kStaged;
  bool progress = false;
  // With progress: true rewrites one line on a terminal; false prints a line every 30 s (logs).
  bool progress_tty = true;
  // Array jobs (--slurm): record only these cells (experiment cell indices) and stop...
  bool record_only = false;
  std::vector<int> cells;
  // ...then, in the fit job, refuse to start while a recording is missing: each missing cell is
  // named on the log with what `describe_missing` knows of its run (its array task's state).
  bool require_recordings = false;
  std::function<MissingCellInfo(const ExperimentCell&)> describe_missing;
};

// What a calibration of these options has to do, found after checking the options and creating
// (or resuming) the output folder: whether it replays recordings, and the cells (experiment cell
// indices) whose recording is missing.
struct CalibrationPlan {
  bool replayed = false;
  std::vector<int> unrecorded;
  int cells = 0;  // matched to the reference table
};
// InputError for bad options, as RunCalibration's.
CalibrationPlan PlanCalibration(const Experiment& experiment, const CalibrateOptions& options);

struct CellScore {
  int triggered = 0, total = 0, measured = 0;
  double ptrig = 0.0;  // 0..1
  double err_m = 0.0, t_s = 0.0;
};

struct CalibrateOutcome {
  std::vector<double> fitted;  // per options.fit key
  double objective_uncalibrated = 0.0, objective = 0.0;
  int evaluations = 0;
  bool replayed = false;
  double wall_s = 0.0;
};

// Throws InputError for bad options (before anything is written); runtime_error when a cell's run
// fails.
CalibrateOutcome RunCalibration(const Experiment& experiment, const CalibrateOptions& options,
                                std::ostream& log);

}  // namespace silbench::experiments
