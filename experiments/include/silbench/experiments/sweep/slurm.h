// `silbench sweep --slurm`: a sweep's unfinished cells as a Slurm array job plus a merge job.
//
// The submission goes into OUT/slurm/submit-<K>/ (K = 1, 2, ... one per submission):
//   cells.txt      line T+1: the cell indices array task T runs (comma-separated)
//   array.sbatch   the array job: task T runs `silbench sweep ... --cells <line T+1> --no-report`
//                  on --cpus-per-task worker processes, each single-threaded
//   merge.sbatch   the merge, submitted with --dependency=afterany:<array job>: writes
//                  results.csv, regression.json, report and manifest once every cell is there,
//                  or names each missing cell with its task's Slurm state (sacct, else scontrol)
//                  and exits 1
//   jobs.json      the job ids (not with --dry-run)
//   task-<T>.out, merge.out   the jobs' logs
// Submitting again submits only the cells that have not finished, and is refused while an
// earlier submission of the folder is still queued or running. The folder must be on a
// filesystem every node sees at the same path (NFS semantics suffice: sweep.h).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/experiments/sweep/experiment.h"
#include "silbench/experiments/sweep/sweep.h"

namespace silbench::experiments {

struct SlurmOptions {
  // sbatch options, without the leading "--": "partition=compute", "time=00:30:00", "exclusive".
  // Both jobs get them, except cpus-per-task (the merge runs on one CPU).
  std::vector<std::string> sbatch;
  std::vector<std::string> setup;  // shell lines both jobs run first ("module load opencv")
  int array_size = 0;              // array tasks; 0: one per unfinished cell, at most 1000
  bool dry_run = false;            // write the scripts, submit nothing
  bool wait = false;               // follow the jobs until the merge has ended
  bool progress = false;           // with wait: a progress line that rewrites itself (a tty)
  int poll_s = 5;                  // with wait: how often squeue is asked
};

// What the jobs run: this silbench (absolute), in the folder it was started from (the jobs `cd`
// there, so the paths below are as the user gave them and the report shows them the same way as
// a local sweep's), the sweep options that name the sweep.
struct SweepInvocation {
  std::string silbench;
  std::string cwd;  // absolute
  std::string experiment;
  std::string out_dir;
  bool quick = false;
  std::string set_file;
};

// A submission: an array job whose task T runs the cells on line T+1 of cells.txt, and a final
// job after it (afterany) that merges them (sweep) or fits to them (calibrate). With no cells,
// the final job alone.
struct SlurmJobs {
  std::string tool;      // "sweep", "calibrate": for the scripts' headers
  std::string job_name;  // unless the user gives job-name
  std::string cwd;       // the jobs cd here (absolute)
  std::string silbench;  // absolute
  // silbench's arguments (shell words): for a task, with $cells and $cpus set; for the final job,
  // with $cells_txt (the submission's cells.txt), $array_job (may be empty) and $cpus set.
  std::string cells_command, final_command;
  std::string final_name;             // "merge", "fit": its script, log and the ids' key
  std::string final_what;             // its scripts' header line
  bool final_uses_task_cpus = false;  // the user's cpus-per-task for the final job too
  std::string result;                 // what the final job writes, for the message
  std::string result_path;            // the same, absolute: --wait's verdict without sacct
};

// Checks the Slurm options, finds sbatch on PATH (not with dry_run) and refuses while an earlier
// submission into `out_abs` is queued or running: InputError, before anything is written.
// Returns sbatch's path.
std::string CheckSlurm(const SlurmOptions& slurm, const std::string& out_abs);

// Writes OUT/slurm/submit-<K>/ for `cells` and submits it (unless dry_run); prints the ids and how
// to follow them. Returns 0, or with `wait` the final job's verdict.
// std::runtime_error saying what sbatch answered when a submission fails (an array left without its
// final job is cancelled).
int SubmitSlurmJobs(const SlurmJobs& jobs, const std::vector<int>& cells, int total_cells,
                    const std::string& out_abs, const std::string& sbatch,
                    const SlurmOptions& slurm, std::ostream& out, std::ostream& log);

std::string ShellQuote(const std::string& word);  // one word for bash, single-quoted

// Checks everything (sbatch on PATH unless dry_run, the options, the output folder, no earlier
// submission still running) before writing anything; InputError otherwise. Writes the scripts,
// submits them, prints the job ids and how to follow them on `out`. Returns the exit code: 0, or
// with `wait` the merge job's verdict (0 when it wrote the report, 1 otherwise).
int SubmitSweep(const Experiment& experiment, const SweepOptions& options,
                const SweepInvocation& invocation, const SlurmOptions& slurm, std::ostream& out,
                std::ostream& log);

// For the merge job: reads cells.txt (InputError naming the file and line when it is not one)
// and describes each missing cell by the state of the array task that ran it.
DescribeMissingCell SlurmMissingCells(const std::string& cells_txt, const std::string& array_job);

// The state of a job or array task ("12_3") from sacct, else scontrol: e.g. "CANCELLED by 0,
// exit 0:15"; `ended_ok` says COMPLETED with exit 0:0. "unknown (...)" when neither knows it.
std::string SlurmJobState(const std::string& job, bool* ended_ok = nullptr);

}  // namespace silbench::experiments
