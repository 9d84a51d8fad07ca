// silbench calibrate: fit scene keys to a reference table, write calibrated.yaml and a report.
#include <cstdio>
#include <iostream>

#include "cli/command.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/calibrate/calibrate.h"
#include "silbench/experiments/sweep/experiment.h"

namespace silbench::cli {
namespace {

class CalibrateCommand final : public Command {
 public:
  explicit CalibrateCommand(CLI::App* sub) {
    sub->add_option("EXPERIMENT", experiment_,
                    "Experiment file (YAML), e.g. experiments/table5.yaml")
        ->required();
    sub->add_option("--reference", options_.reference_path,
                    "Reference table (CSV: d_cm, v_mps, triggered, total, ptrig_pct, err_cm,\n"
                    "t_ms); default: the experiment's `reference`");
    sub->add_option("--fit", fit_,
                    "Keys to fit, KEY or KEY=LO:HI, comma-separated or repeated, e.g.\n"
                    "perception.detector.error_model.bias_x=-0.5:0.1 (the error model's keys\n"
                    "have default ranges)")
        ->required()
        ->delimiter(',');
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder: new, empty, or one this calibration started (resumes it)")
        ->required();
    sub->add_option("--set", options_.set,
                    "A fixed scene override for every evaluation, key=value (repeatable)");
    sub->add_option("--set-file", set_file_, "Fixed scene overrides from a file with a `set:` map")
        ->check(CLI::ExistingFile);
    sub->add_option("--jobs,-j", options_.jobs,
                    "Worker processes for the runs (1..256; default: one per core)");
    sub->add_flag("--quick", options_.quick,
                  "The experiment's quick_targets per cell instead of targets");
    sub->add_option("--max-evals", options_.max_evals,
                    "Evaluations of the main fit (default: 60 per key when replaying, 20 per key\n"
                    "when every evaluation runs the cells)");
    sub->add_option("--bootstrap", options_.bootstrap,
                    "Refits on bootstrap resamples of the cells, for the fitted values'\n"
                    "uncertainty (0..1000; default 20)");
  }

  int Run(bool tty) override {
    if (options_.jobs < 0 || options_.jobs > 256) {
      throw InputError("--jobs", "--jobs", 0, "must be 1..256 (0: one per core)");
    }
    for (const std::string& f : fit_) options_.fit.push_back(experiments::ParseFitKey(f));
    experiments::Experiment experiment = experiments::LoadExperiment(experiment_);
    if (!set_file_.empty()) experiments::AddSetFile(set_file_, &experiment);
    options_.progress = true;
    options_.progress_tty = tty;
    const experiments::CalibrateOutcome out =
        experiments::RunCalibration(experiment, options_, std::cerr);
    std::fprintf(stderr,
                 "calibrated in %.0f s: %d evaluations (%s), objective %.4g (uncalibrated %.4g)\n",
                 out.wall_s, out.evaluations, out.replayed ? "replayed" : "full runs",
                 out.objective, out.objective_uncalibrated);
    std::cout << "calibrated: " << options_.out_dir << "/calibrated.yaml (report.html, fit.json, "
              << "cells.csv, loo.csv)\n";
    return 0;
  }

 private:
  std::string experiment_;
  std::vector<std::string> fit_;
  std::string set_file_;
  experiments::CalibrateOptions options_;
};

[[maybe_unused]] const bool kCalibrateRegistered = RegisterCommand(
    {35, "calibrate",
     "Fit scene keys (the detector error model, device jitter, exposure, ...) within their\n"
     "ranges so that an experiment's cells match a reference table's Ptrig and Err (e.g. the\n"
     "paper's Table 5), by NLopt's DIRECT-L then Subplex on fixed seeds. Keys that act after\n"
     "the detector are fitted by replaying recorded passes (each cell rendered once). Writes\n"
     "DIR/calibrated.yaml (for --set-file), report.html, fit.json (bootstrap uncertainty),\n"
     "cells.csv and loo.csv (each cell predicted by a fit on the others). Resumable.",
     [](CLI::App* sub) { return std::make_unique<CalibrateCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
