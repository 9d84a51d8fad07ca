// The cluster options `sweep` and `calibrate` share: --slurm and its settings, and what their
// array jobs run (--cells, --slurm-tasks, --slurm-array-job).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "silbench/experiments/sweep/slurm.h"
#include "silbench/experiments/sweep/sweep.h"

namespace silbench::cli {

struct SlurmArgs {
  bool slurm = false;
  experiments::SlurmOptions options;
  std::string cells;            // --cells
  std::string slurm_tasks;      // --slurm-tasks: a submission's cells.txt
  std::string slurm_array_job;  // --slurm-array-job
  CLI::Option* cells_option = nullptr;

  // Adds the options; `final_job` names what runs after the array ("merge", "fit"), `needs` is
  // the option --slurm-tasks needs (e.g. --merge; null: none). Returns the --slurm flag.
  CLI::Option* AddTo(CLI::App* cmd, const std::string& final_job, const std::string& result,
                     CLI::Option* needs);

  std::vector<int> Cells() const;  // --cells parsed (InputError, key --cells)
  // What --slurm-tasks and --slurm-array-job say of a missing cell (empty without them).
  experiments::DescribeMissingCell Describe() const;
};

std::string SelfPath();  // this executable's absolute path (what the jobs run)

}  // namespace silbench::cli
