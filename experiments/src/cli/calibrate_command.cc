// silbench calibrate: fit scene keys to a reference table, write calibrated.yaml and a report.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/command.h"
#include "cli/slurm_args.h"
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
                    "Evaluations of the main fit (default: 100 per key when replaying, 20 per key\n"
                    "when every evaluation runs the cells)");
    sub->add_option("--bootstrap", options_.bootstrap,
                    "Refits on bootstrap resamples of the cells, for the fitted values'\n"
                    "uncertainty (0..1000; default 20)");
    sub->add_option("--search", search_,
                    "The main fit's search: staged (from the bench's own values: the error\n"
                    "model's box terms on Err, then the other keys, each scanned over its range,\n"
                    "then all from several starts) or direct (DIRECT-L from the ranges' centre,\n"
                    "then Subplex: the search of the calibrations before issue 35)")
        ->check(CLI::IsMember({"staged", "direct"}))
        ->default_val("staged");
    sub->add_flag("--record-only", options_.record_only,
                  "Record the cells (all, or --cells) and stop: what the array tasks of\n"
                  "--slurm run")
        ->group("What the array jobs run");
    CLI::Option* slurm = slurm_.AddTo(sub, "fit", "calibrated.yaml", nullptr);
    for (const char* other : {"--record-only", "--jobs"}) slurm->excludes(sub->get_option(other));
  }

  int Run(bool tty) override {
    if (options_.jobs < 0 || options_.jobs > 256) {
      throw InputError("--jobs", "--jobs", 0, "must be 1..256 (0: one per core)");
    }
    for (const std::string& f : fit_) options_.fit.push_back(experiments::ParseFitKey(f));
    options_.search =
        search_ == "direct" ? experiments::FitSearch::kDirect : experiments::FitSearch::kStaged;
    experiments::Experiment experiment = experiments::LoadExperiment(experiment_);
    if (!set_file_.empty()) silbench::experiments::AddSetFile(set_file_, &experiment);
    options_.progress = true;
    options_.progress_tty = tty;
    options_.cells = slurm_.Cells();
    if (slurm_.slurm) return Submit(experiment, tty);
    if (!slurm_.slurm_tasks.empty()) {
      options_.require_recordings = true;
      options_.describe_missing = slurm_.Describe();
    }
    const experiments::CalibrateOutcome out =
        experiments::RunCalibration(experiment, options_, std::cerr);
    if (options_.record_only) {
      std::cout << "recorded; the fit is left to a run without --record-only\n";
      return 0;
    }
    std::fprintf(stderr,
                 "calibrated in %.0f s: %d evaluations (%s), objective %.4g (uncalibrated %.4g)\n",
                 out.wall_s, out.evaluations, out.replayed ? "replayed" : "full runs",
                 out.objective, out.objective_uncalibrated);
    std::cout << "calibrated: " << options_.out_dir << "/calibrated.yaml (report.html, fit.json, "
              << "cells.csv, loo.csv)\n";
    return 0;
  }

 private:
  // --slurm: the cells without a recording as an array job (--record-only), then the fit.
  int Submit(const experiments::Experiment& experiment, bool tty) {
    namespace fs = std::filesystem;
    experiments::SlurmJobs jobs;
    jobs.cwd = fs::current_path().string();
    const std::string out_abs = (fs::path(jobs.cwd) / options_.out_dir).lexically_normal().string();
    const std::string sbatch = experiments::CheckSlurm(slurm_.options, out_abs);
    const experiments::CalibrationPlan plan = experiments::PlanCalibration(experiment, options_);
    using experiments::ShellQuote;
    std::string fit;
    for (const std::string& f : fit_) fit += (fit.empty() ? "" : ",") + f;
    std::string cal = "calibrate " + ShellQuote(experiment_) + " --out " +
                      ShellQuote(options_.out_dir) + " --fit " + ShellQuote(fit);
    if (!options_.reference_path.empty())
      cal += " --reference " + ShellQuote(options_.reference_path);
    for (const std::string& s : options_.set) cal += " --set " + ShellQuote(s);
    if (!set_file_.empty()) cal += " --set-file " + ShellQuote(set_file_);
    if (options_.quick) cal += " --quick";
    if (options_.max_evals > 0) cal += " --max-evals " + std::to_string(options_.max_evals);
    cal += " --bootstrap " + std::to_string(options_.bootstrap) + " --search " + search_;
    jobs.tool = "calibrate";
    jobs.job_name = "silbench-calibrate-" + experiment.name;
    jobs.silbench = SelfPath();
    jobs.cells_command = cal + " --record-only --cells \"$cells\" --jobs \"$cpus\"";
    jobs.final_command = cal +
                         " --slurm-tasks \"$cells_txt\" ${array_job:+--slurm-array-job "
                         "\"$array_job\"} --jobs \"$cpus\"";
    jobs.final_name = "fit";
    jobs.final_what =
        "The fit, run after the array job (its id as $1) on the recordings; when one is\n"
        "# missing it names the cell with its array task's state and fits nothing (exit 1).";
    jobs.final_uses_task_cpus = true;
    jobs.result = options_.out_dir + "/calibrated.yaml";
    jobs.result_path = out_abs + "/calibrated.yaml";
    slurm_.options.progress = tty;
    if (!plan.replayed) {
      std::cout << "every evaluation runs the cells (a fitted key acts before the detector): "
                   "submitting the fit alone, on cpus-per-task workers\n";
    }
    return experiments::SubmitSlurmJobs(jobs, plan.unrecorded, plan.cells, out_abs, sbatch,
                                        slurm_.options, std::cout, std::cerr);
  }

  std::string experiment_;
  std::vector<std::string> fit_;
  std::string set_file_;
  std::string search_ = "staged";
  SlurmArgs slurm_;
  experiments::CalibrateOptions options_;
};

[[maybe_unused]] const bool kCalibrateRegistered = RegisterCommand(
    {35, "calibrate",
     "Fit scene keys (the detector error model, device jitter, exposure, ...) within their\n"
     "ranges so that an experiment's cells match a reference table's Ptrig and Err (e.g. the\n"
     "paper's Table 5): each key scanned over its range, then Subplex from several starts, on\n"
     "fixed seeds. Keys that act after the detector are fitted by replaying recorded passes\n"
     "(each cell rendered once). Writes\n"
     "DIR/calibrated.yaml (for --set-file), report.html, fit.json (bootstrap uncertainty),\n"
     "cells.csv and loo.csv (each cell predicted by a fit on the others). Resumable.",
     [](CLI::App* sub) { return std::make_unique<CalibrateCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
