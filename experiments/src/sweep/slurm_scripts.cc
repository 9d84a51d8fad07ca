// The job scripts of `--slurm`: the user's sbatch options checked, the array job's and the final
// job's scripts written (#SBATCH lines, set-up lines, the silbench command).
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"
#include "sweep/slurm_internal.h"

namespace silbench::experiments {

std::vector<SbatchOption> ParseSbatchOptions(const std::vector<std::string>& given) {
  static const std::map<std::string, std::string> kOwn = {
      {"array", "use --array-size"},
      {"output", "the logs go to OUT/slurm/submit-<K>/"},
      {"error", "the logs go to OUT/slurm/submit-<K>/"},
      {"dependency", "the final job's dependency is set by silbench"},
      {"parsable", "silbench reads the job ids itself"},
      {"wrap", "silbench writes the job scripts"},
      {"wait", "use --wait"},
      {"clusters",
       "submit from a login node of the cluster that is to run the jobs: the "
       "queries that follow them ask the local cluster"}};
  std::vector<SbatchOption> opts;
  for (const std::string& g : given) {
    SbatchOption o;
    const std::size_t eq = g.find('=');
    o.key = g.substr(0, eq);
    if (eq != std::string::npos) {
      o.value = g.substr(eq + 1);
      o.has_value = true;
    }
    if (o.key.rfind("--", 0) == 0) o.key = o.key.substr(2);
    const bool name_ok = o.key.size() >= 2 && std::islower(static_cast<unsigned char>(o.key[0])) &&
                         std::all_of(o.key.begin(), o.key.end(), [](char c) {
                           return std::islower(static_cast<unsigned char>(c)) ||
                                  std::isdigit(static_cast<unsigned char>(c)) || c == '-';
                         });
    if (!name_ok) {
      throw InputError("--slurm-opt", "--slurm-opt", 0,
                       "'" + g +
                           "': expected KEY=VALUE or KEY with sbatch's long option name, e.g. "
                           "partition=compute, time=01:00:00 or exclusive");
    }
    for (const auto& [name, why] : kOwn) {
      if (name.rfind(o.key, 0) == 0) {
        throw InputError("--slurm-opt", "--slurm-opt", 0,
                         "'" + o.key + "'" + (o.key == name ? "" : " (--" + name + ")") +
                             " is set by silbench (" + why + ")");
      }
    }
    if (o.value.find_first_of(" \t\n\r#'\"\\") != std::string::npos) {
      throw InputError("--slurm-opt", "--slurm-opt", 0,
                       "'" + g +
                           "': the value holds a blank, '#', a quote or a backslash, which an "
                           "#SBATCH line cannot carry");
    }
    if (o.key == "cpus-per-task") {
      char* end = nullptr;
      const long n = std::strtol(o.value.c_str(), &end, 10);
      if (o.value.empty() || *end != '\0' || n < 1 || n > 256) {
        throw InputError("--slurm-opt", "--slurm-opt", 0,
                         "cpus-per-task: must be a whole number in [1, 256] (the worker "
                         "processes of a task), got '" +
                             o.value + "'");
      }
    }
    opts.push_back(o);
  }
  return opts;
}

const SbatchOption* Find(const std::vector<SbatchOption>& opts, const std::string& key) {
  for (const SbatchOption& o : opts) {
    if (o.key == key) return &o;
  }
  return nullptr;
}

namespace {

namespace fs = std::filesystem;

std::string Header(const SlurmJobs& jobs, const fs::path& sub, const std::string& what) {
  return "#!/bin/bash\n# Written by `silbench " + jobs.tool + " --slurm` into " + sub.string() +
         ".\n# " + what + "\n";
}

// The user's job-name, else ours with anything but [A-Za-z0-9._-] made '_' (an #SBATCH line
// ends at a space).
std::string JobName(const SlurmJobs& jobs, const std::vector<SbatchOption>& opts) {
  const SbatchOption* given = Find(opts, "job-name");
  if (given) return given->value;
  std::string name = jobs.job_name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return name;
}

// The user's set-up lines, under `set -eo pipefail` only (module and conda scripts read unset
// variables), then -u for the rest.
std::string Setup(const SlurmOptions& s) {
  std::string r = "set -eo pipefail\n";
  for (const std::string& line : s.setup) r += line + "\n";
  return r + "set -u\n";
}

// The lines both scripts end with: the thread settings, this folder, silbench.
std::string Run(const SlurmJobs& jobs, const std::string& args) {
  std::string r = "cpus=${SLURM_CPUS_PER_TASK:-1}\n";
  r += "# One worker process per CPU of the job, each on one thread (llvmpipe, OpenCV, OpenMP).\n";
  r += "export LP_NUM_THREADS=0 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1\n";
  r += "cd " + ShellQuote(jobs.cwd) + "\n";
  return r + "exec " + ShellQuote(jobs.silbench) + " " + args + "\n";
}

}  // namespace

std::string ArrayScript(const SlurmJobs& jobs, const SlurmOptions& s,
                        const std::vector<SbatchOption>& opts, const fs::path& sub, int tasks) {
  std::ostringstream o;
  o << Header(jobs, sub, "Array task T runs the cells on line T+1 of cells.txt.");
  o << "#SBATCH --job-name=" << JobName(jobs, opts) << "\n";
  o << "#SBATCH --array=0-" << tasks - 1 << "\n";
  o << "#SBATCH --output=" << (sub / "task-%a.out").string() << "\n";
  if (!Find(opts, "cpus-per-task")) o << "#SBATCH --cpus-per-task=1\n";
  for (const SbatchOption& opt : opts) {
    if (opt.key != "job-name") o << opt.Line() << "\n";
  }
  o << Setup(s);
  o << "cells=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" "
    << ShellQuote((sub / "cells.txt").string()) << ")\n";
  o << "if [ -z \"$cells\" ]; then\n"
    << "  echo \"silbench: array task $SLURM_ARRAY_TASK_ID has no line in cells.txt\" >&2\n"
    << "  exit 1\nfi\n";
  o << "echo \"silbench: array task $SLURM_ARRAY_TASK_ID on $(hostname): cells $cells\"\n";
  o << Run(jobs, jobs.cells_command);
  return o.str();
}

std::string FinalScript(const SlurmJobs& jobs, const SlurmOptions& s,
                        const std::vector<SbatchOption>& opts, const fs::path& sub) {
  std::ostringstream o;
  o << Header(jobs, sub, jobs.final_what);
  o << "#SBATCH --job-name=" << JobName(jobs, opts) << "-" << jobs.final_name << "\n";
  o << "#SBATCH --output=" << (sub / (jobs.final_name + ".out")).string() << "\n";
  if (!jobs.final_uses_task_cpus || !Find(opts, "cpus-per-task")) {
    o << "#SBATCH --cpus-per-task=1\n";
  }
  for (const SbatchOption& opt : opts) {
    if (opt.key == "job-name" || (opt.key == "cpus-per-task" && !jobs.final_uses_task_cpus)) {
      continue;
    }
    o << opt.Line() << "\n";
  }
  o << Setup(s);
  o << "cells_txt=" << ShellQuote((sub / "cells.txt").string()) << "\n";
  o << "array_job=${1:-}  # the array job's id, for its tasks' states\n";
  o << Run(jobs, jobs.final_command);
  return o.str();
}

void WriteScript(const fs::path& path, const std::string& text) {
  io::WriteFileAtomic(path.string(), text);
  ::chmod(path.c_str(), 0755);
}

}  // namespace silbench::experiments
