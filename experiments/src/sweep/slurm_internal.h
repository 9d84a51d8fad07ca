// The parts of `--slurm` (sweep/slurm.h) that its files share: the programs it runs from PATH
// (slurm_programs.cc), the sbatch options and job scripts (slurm_scripts.cc) and the questions
// to the queue (slurm_queue.cc); slurm.cc checks, writes and submits a submission with them.
// Private to sweep/.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/core/subprocess.h"
#include "silbench/experiments/sweep/slurm.h"

namespace silbench::experiments {

// `name`'s full path on PATH, or "" when it is not there (core/subprocess.h).
using silbench::FindOnPath;

// slurm_programs.cc

struct ProgramResult {
  int status = -1;  // exit status; -1: it could not be started or died of a signal
  std::string out, err;
};

// Runs argv[0] (looked up on PATH) to its end with its output captured; stdin is /dev/null. A
// program that cannot be started gives status 127 and "cannot run NAME: WHY\n" as its err.
ProgramResult RunProgram(const std::vector<std::string>& argv);

std::string Trim(std::string s);  // without the blanks at either end

// slurm_scripts.cc

struct SbatchOption {
  std::string key, value;  // value empty: a flag ("exclusive")
  bool has_value = false;
  std::string Line() const { return "#SBATCH --" + key + (has_value ? "=" + value : ""); }
};

// --slurm-opt KEY[=VALUE]: long sbatch option names only, none of those silbench sets itself,
// nor an abbreviation of one (sbatch takes unique prefixes: "arr" is --array), and values that
// an #SBATCH line carries as they are (sbatch splits those lines at blanks, ends them at '#').
std::vector<SbatchOption> ParseSbatchOptions(const std::vector<std::string>& given);

// The option named `key`, or null.
const SbatchOption* Find(const std::vector<SbatchOption>& opts, const std::string& key);

// The scripts of submission folder `sub`: the array job of `tasks` tasks and the final job.
std::string ArrayScript(const SlurmJobs& jobs, const SlurmOptions& s,
                        const std::vector<SbatchOption>& opts, const std::filesystem::path& sub,
                        int tasks);
std::string FinalScript(const SlurmJobs& jobs, const SlurmOptions& s,
                        const std::vector<SbatchOption>& opts, const std::filesystem::path& sub);
void WriteScript(const std::filesystem::path& path, const std::string& text);  // executable

// slurm_queue.cc

// Refuses a submission while an earlier one into the same folder is still queued or running
// (its cells would run twice).
void CheckNoActiveSubmission(const std::filesystem::path& slurm_dir);

// --wait: squeue until both jobs have left the queue, with a progress line; then the final
// job's verdict and its log.
// The progress lines go to `log` (stderr, the terminal `progress` was decided on).
int Follow(const std::string& array_job, const std::string& final_job, int tasks,
           const std::filesystem::path& final_log, const SlurmJobs& jobs,
           std::filesystem::file_time_type submitted, const SlurmOptions& s, std::ostream& out,
           std::ostream& log);

}  // namespace silbench::experiments
