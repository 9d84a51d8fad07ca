// silbench sweep: every cell of an experiment file, resumable, then the report.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/command.h"
#include "cli/slurm_args.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/sweep/experiment.h"
#include "silbench/experiments/sweep/slurm.h"
#include "silbench/experiments/sweep/sweep.h"

namespace silbench::cli {
namespace {

// "I/N" -> (I, N); InputError (key --shard) otherwise.
void ParseShard(const std::string& shard, experiments::SweepOptions* o) {
  const auto slash = shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    o->shard_index = std::stoi(shard.substr(0, slash), &a);
    o->shard_count = std::stoi(shard.substr(slash + 1), &b);
    if (a != slash || b != shard.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw InputError("--shard", "--shard", 0, "expected I/N, e.g. 0/4, got '" + shard + "'");
  }
}

class SweepCommand final : public Command {
 public:
  explicit SweepCommand(CLI::App* sub) {
    sub->add_option("EXPERIMENT", experiment_, "Experiment file (YAML)")->required();
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder: new, empty, or one this experiment started (resumes it)")
        ->required();
    sub->add_option("--jobs,-j", options_.jobs, "Worker processes (1..256; default: one per core)");
    sub->add_flag("--quick", options_.quick,
                  "A first look: the experiment's quick_targets per cell instead of targets");
    sub->add_option("--set-file", set_file_,
                    "Scene overrides for every cell from a file with a `set:` map (dotted keys),\n"
                    "e.g. experiments/calibration/trunk_seek_table5/calibrated.yaml")
        ->check(CLI::ExistingFile);
    sub->add_option("--shard", shard_,
                    "I/N: run only the cells with index % N == I (one task of an array job,\n"
                    "e.g. Slurm's $SLURM_ARRAY_TASK_ID/N); the report is written by whichever\n"
                    "run finds every cell finished");

    auto* merge = sub->add_flag("--merge", options_.merge_only,
                                "Run no cell: write the report when every cell is there, else\n"
                                "name the missing cells and exit 1")
                      ->group("What the array jobs run");
    sub->add_flag("--no-report", no_report_,
                  "Leave the report to a later --merge even when every cell is there")
        ->group("What the array jobs run");
    CLI::Option* slurm = slurm_.AddTo(sub, "merge", "the report", merge);
    // An array task's workers are its cpus-per-task (--slurm-opt), its share of the cells and
    // the report the merge's.
    for (const char* other : {"--shard", "--merge", "--no-report", "--jobs"}) {
      slurm->excludes(sub->get_option(other));
    }
  }

  int Run(bool tty) override {
    if (!shard_.empty()) ParseShard(shard_, &options_);
    options_.cells = slurm_.Cells();
    options_.write_report = !no_report_;
    experiments::Experiment experiment = experiments::LoadExperiment(experiment_);
    if (!set_file_.empty()) silbench::experiments::AddSetFile(set_file_, &experiment);
    options_.progress = tty;
    if (slurm_.slurm) {
      experiments::SweepInvocation inv;
      inv.silbench = SelfPath();
      inv.cwd = std::filesystem::current_path().string();
      inv.experiment = experiment_;
      inv.out_dir = options_.out_dir;
      inv.quick = options_.quick;
      inv.set_file = set_file_;
      slurm_.options.progress = tty;
      return experiments::SubmitSweep(experiment, options_, inv, slurm_.options, std::cout,
                                      std::cerr);
    }
    const experiments::SweepOutcome outcome =
        experiments::RunSweep(experiment, options_, std::cerr, slurm_.Describe());
    if (options_.merge_only) {
      if (!outcome.report_written) {
        std::cerr << "run the same `silbench sweep` command again to run (or, with --slurm, "
                     "submit) only the missing cells\n";
        return kExitFailure;
      }
      std::cout << "merged " << outcome.cells << " cells; report: " << options_.out_dir
                << "/report.html (results.csv, regression.json, plots/)\n";
      return 0;
    }
    const auto& tm = outcome.timing;
    const double busy = tm.physics_s + tm.render_s + tm.perception_s;
    if (outcome.ran > 0 && busy > 0.0) {
      std::fprintf(stderr,
                   "ran %d cells in %.1f s: %lld frames, %.0f frames/s; worker time: physics "
                   "%.0f%%, render %.0f%%, perception %.0f%% (of %.1f s)\n",
                   outcome.ran, outcome.wall_s, static_cast<long long>(outcome.frames),
                   outcome.frames / std::max(outcome.wall_s, 1e-9), 100 * tm.physics_s / busy,
                   100 * tm.render_s / busy, 100 * tm.perception_s / busy, busy);
    }
    if (outcome.failed > 0) {
      std::cerr << "failed: " << outcome.failed
                << " cell(s); run the same command again to retry them\n";
      return kExitFailure;
    }
    if (outcome.report_written) {
      std::cout << "report: " << options_.out_dir << "/report.html (results.csv, "
                << "regression.json, plots/)\n";
    } else if (!options_.write_report) {
      std::cout << "cells done; the report is left to `--merge`\n";
    } else {
      std::cout << "shard done; the report is written once every cell has finished\n";
    }
    return 0;
  }

 private:
  std::string experiment_;
  std::string shard_;
  std::string set_file_;
  bool no_report_ = false;
  SlurmArgs slurm_;
  experiments::SweepOptions options_;
};

[[maybe_unused]] const bool kSweepRegistered = RegisterCommand(
    {30, "sweep",
     "Run every cell of an experiment file (a grid over scene keys, e.g. "
     "experiments/table5.yaml)\n"
     "as an independent, deterministic closed-loop run, on parallel worker processes.\n"
     "Resumable: finished cells are kept under DIR/cells; run the same command again to\n"
     "finish an interrupted sweep. When every cell is there, writes DIR/results.csv (one row\n"
     "per cell), regression.json (the T(d, v) model), plots/*.png, report.html and\n"
     "MANIFEST.sha256.\n"
     "On a cluster, --slurm submits the cells as an array job and the report as a merge job.",
     [](CLI::App* sub) { return std::make_unique<SweepCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
