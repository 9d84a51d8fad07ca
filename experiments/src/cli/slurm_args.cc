#include "cli/slurm_args.h"

#include <filesystem>
#include <sstream>

#include "silbench/core/errors.h"

namespace silbench::cli {

CLI::Option* SlurmArgs::AddTo(CLI::App* cmd, const std::string& final_job,
                              const std::string& result, CLI::Option* needs) {
  const char* cluster = "Cluster (Slurm)";
  CLI::Option* flag =
      cmd->add_flag("--slurm", slurm,
                    "Submit the unfinished cells as a Slurm array job plus a " + final_job +
                        " job that\nruns after it (--dependency=afterany) and writes " + result +
                        "; prints\nthe job ids. OUT must be on a filesystem every node sees. Run "
                        "it again to\nsubmit only the cells that failed. Scripts and logs: "
                        "OUT/slurm/submit-<K>/")
          ->group(cluster);
  cmd->add_option("--slurm-opt", options.sbatch,
                  "KEY=VALUE or KEY: an sbatch option for both jobs (repeatable), e.g.\n"
                  "partition=compute, time=00:30:00, account=lab, cpus-per-task=4 (default 1),\n"
                  "mem-per-cpu=2G")
      ->allow_extra_args(false)
      ->needs(flag)
      ->group(cluster);
  cmd->add_option("--slurm-setup", options.setup,
                  "A shell line both jobs run first (repeatable), e.g. 'module load opencv'")
      ->allow_extra_args(false)
      ->needs(flag)
      ->group(cluster);
  cmd->add_option("--array-size", options.array_size,
                  "Array tasks (1..1000; default: one per unfinished cell); the cells are\n"
                  "dealt to them in turn")
      ->needs(flag)
      ->group(cluster);
  cmd->add_flag("--dry-run", options.dry_run,
                "Write the job scripts without submitting them (prints how to submit)")
      ->needs(flag)
      ->group(cluster);
  cmd->add_flag("--wait", options.wait,
                "Follow the jobs until the " + final_job +
                    " job has ended, then print its log; exit 0\nwhen it succeeded")
      ->needs(flag)
      ->group(cluster);

  const char* internals = "What the array jobs run";
  cells_option = cmd->add_option("--cells", cells,
                                 "Only these cell indices (comma-separated; the cell numbers of "
                                 "results.csv)")
                     ->group(internals);
  flag->excludes(cells_option);
  CLI::Option* tasks = cmd->add_option("--slurm-tasks", slurm_tasks,
                                       "A submission's cells.txt, to name each missing cell's "
                                       "array task")
                           ->check(CLI::ExistingFile)
                           ->group(internals);
  if (needs) tasks->needs(needs);
  flag->excludes(tasks);
  cmd->add_option("--slurm-array-job", slurm_array_job,
                  "With --slurm-tasks: the array job's id, to report each task's Slurm state")
      ->needs(tasks)
      ->group(internals);
  return flag;
}

std::vector<int> SlurmArgs::Cells() const {
  std::vector<int> out;
  if (cells.empty()) {
    if (cells_option && cells_option->count() > 0) {
      throw InputError("--cells", "--cells", 0, "no cell given (an empty list)");
    }
    return out;
  }
  std::stringstream ss(cells);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    try {
      out.push_back(std::stoi(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw InputError("--cells", "--cells", 0,
                       "expected comma-separated cell indices, e.g. 0,4,8, got '" + cells + "'");
    }
  }
  return out;
}

experiments::DescribeMissingCell SlurmArgs::Describe() const {
  if (slurm_tasks.empty()) return {};
  return experiments::SlurmMissingCells(slurm_tasks, slurm_array_job);
}

std::string SelfPath() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("silbench") : p.string();
}

}  // namespace silbench::cli
