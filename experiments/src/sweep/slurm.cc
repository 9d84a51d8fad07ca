// `--slurm`'s submission: the options and the output folder checked before anything is written,
// then OUT/slurm/submit-<K>/ (cells.txt, the scripts, jobs.json) written and submitted with
// sbatch; and the sweep's submission (SubmitSweep).
#include "silbench/experiments/sweep/slurm.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"
#include "sweep/slurm_internal.h"

namespace silbench::experiments {

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr int kMaxArrayTasks = 1000;  // Slurm's default MaxArraySize is 1001 (indices 0..1000)

// A path Slurm's #SBATCH lines and file name patterns carry as it is.
void CheckSlurmPath(const std::string& what, const std::string& path) {
  if (path.find_first_of(" \t\n\r'\"\\%#") != std::string::npos) {
    throw InputError("--slurm", "--slurm", 0,
                     what + " '" + path +
                         "' holds a blank, quote, backslash, '#' or '%', which sbatch's #SBATCH "
                         "lines and log name patterns cannot carry; choose another");
  }
}

// OUT/slurm/submit-<K> for the next K, created (two submitters racing get different ones).
fs::path NewSubmissionDir(const fs::path& slurm_dir) {
  fs::create_directories(slurm_dir);
  int next = 1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(slurm_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("submit-", 0) == 0) next = std::max(next, std::atoi(name.c_str() + 7) + 1);
  }
  for (;; ++next) {
    const fs::path dir = slurm_dir / ("submit-" + std::to_string(next));
    if (fs::create_directory(dir)) return dir;
  }
}

// sbatch refused (`queued` false), or exited 0 without a job id that could be read (`queued`
// true: a site's wrapper may have queued it all the same).
struct SbatchError : std::runtime_error {
  SbatchError(const std::string& what, bool maybe_queued)
      : std::runtime_error(what), queued(maybe_queued) {}
  bool queued;
};

// sbatch --parsable ARGS...: the job id ("123", from the last line "123" or "123;cluster").
std::string Sbatch(const std::string& sbatch, std::vector<std::string> args) {
  args.insert(args.begin(), {sbatch, "--parsable"});
  const ProgramResult r = RunProgram(args);
  std::string id, line;
  std::stringstream lines(r.out);
  while (std::getline(lines, line)) {
    if (!Trim(line).empty()) id = Trim(line);
  }
  id = id.substr(0, id.find(';'));
  const bool numeric = !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (r.status == 0 && numeric) return id;
  std::string cmd;
  for (const std::string& a : args) cmd += (cmd.empty() ? "" : " ") + a;
  if (r.status == 0) {
    throw SbatchError(cmd + " exited 0 but printed no job id ('" + Trim(r.out) +
                          "'): the job may be queued all the same; look with squeue and "
                          "scancel it before submitting again",
                      true);
  }
  throw SbatchError(cmd + " failed (exit " + std::to_string(r.status) + "): " + Trim(r.err + r.out),
                    false);
}

}  // namespace

std::string CheckSlurm(const SlurmOptions& s, const std::string& out_abs) {
  ParseSbatchOptions(s.sbatch);
  if (s.array_size < 0 || s.array_size > kMaxArrayTasks) {
    throw InputError("--array-size", "--array-size", 0,
                     "must be in [1, " + std::to_string(kMaxArrayTasks) +
                         "] (0: one task per unfinished cell), got " +
                         std::to_string(s.array_size));
  }
  for (const std::string& line : s.setup) {
    if (line.find_first_of("\n\r") != std::string::npos) {
      throw InputError("--slurm-setup", "--slurm-setup", 0, "one shell line each, no newlines");
    }
  }
  if (s.wait && s.dry_run) {
    throw InputError("--wait", "--wait", 0,
                     "--wait follows the jobs submitted, so it cannot go with --dry-run");
  }
  std::string sbatch;
  if (!s.dry_run) {
    sbatch = FindOnPath("sbatch");
    if (sbatch.empty()) {
      throw InputError("--slurm", "--slurm", 0,
                       "sbatch is not on PATH: run this on a Slurm login node (load its module "
                       "first where the cluster uses modules), or add --dry-run to write the job "
                       "scripts without submitting them");
    }
  }
  CheckSlurmPath("the output folder", out_abs);
  if (!s.dry_run) CheckNoActiveSubmission(fs::path(out_abs) / "slurm");
  return sbatch;
}

int SubmitSlurmJobs(const SlurmJobs& jobs, const std::vector<int>& cells, int total_cells,
                    const std::string& out_abs, const std::string& sbatch, const SlurmOptions& s,
                    std::ostream& out, std::ostream& log) {
  const fs::file_time_type submitted = fs::file_time_type::clock::now();
  const std::vector<SbatchOption> opts = ParseSbatchOptions(s.sbatch);
  const int n = static_cast<int>(cells.size());
  const int tasks = std::min(s.array_size > 0 ? s.array_size : kMaxArrayTasks, n);
  const fs::path sub = NewSubmissionDir(fs::path(out_abs) / "slurm");
  std::string cells_txt;
  for (int t = 0; t < tasks; ++t) {
    std::string line;
    for (int p = t; p < n; p += tasks) {
      line += (line.empty() ? "" : ",") + std::to_string(cells[static_cast<std::size_t>(p)]);
    }
    cells_txt += line + "\n";
  }
  io::WriteFileAtomic((sub / "cells.txt").string(), cells_txt);
  const fs::path array_script = sub / "array.sbatch";
  const fs::path final_script = sub / (jobs.final_name + ".sbatch");
  const fs::path final_log = sub / (jobs.final_name + ".out");
  if (tasks > 0) WriteScript(array_script, ArrayScript(jobs, s, opts, sub, tasks));
  WriteScript(final_script, FinalScript(jobs, s, opts, sub));
  const SbatchOption* cpus = Find(opts, "cpus-per-task");
  const std::string per_task = (cpus ? cpus->value : std::string("1")) + " CPU(s) each";
  if (s.dry_run) {
    out << "wrote " << sub.string() << "/: " << n << " of " << total_cells << " cells on " << tasks
        << " array tasks (" << per_task << ") and the " << jobs.final_name
        << " job; nothing submitted. To submit them:\n";
    if (tasks > 0) {
      out << "  id=$(sbatch --parsable " << array_script.string() << ")\n"
          << "  sbatch --dependency=afterany:$id " << final_script.string() << " $id\n";
    } else {
      out << "  sbatch " << final_script.string() << "\n";
    }
    return 0;
  }

  json ids;
  std::string array_job;
  if (tasks > 0) {
    try {
      array_job = Sbatch(sbatch, {array_script.string()});
    } catch (const SbatchError& e) {
      std::error_code ec;
      if (!e.queued) fs::remove_all(sub, ec);  // nothing was submitted: leave no trace
      throw;
    }
    ids["array_job"] = array_job;
    ids["tasks"] = tasks;
    ids["cells"] = n;
    io::WriteFileAtomic((sub / "jobs.json").string(), ids.dump(2) + "\n");
  }
  std::string final_job;
  try {
    final_job = tasks > 0 ? Sbatch(sbatch, {"--dependency=afterany:" + array_job,
                                            final_script.string(), array_job})
                          : Sbatch(sbatch, {final_script.string()});
  } catch (const SbatchError& e) {
    if (tasks == 0) {
      std::error_code ec;
      if (!e.queued) fs::remove_all(sub, ec);
      throw;
    }
    // An array without its final job would be left half-done: cancel it, and say how that went.
    const ProgramResult cancel = RunProgram({"scancel", array_job});
    throw std::runtime_error(
        std::string(e.what()) + "; " +
        (cancel.status == 0
             ? "cancelled array job " + array_job + " again, so nothing is left queued"
             : "and cancelling array job " + array_job + " failed too (" +
                   Trim(cancel.err + cancel.out) + "): run `scancel " + array_job + "` yourself"));
  }
  ids[jobs.final_name + "_job"] = final_job;
  io::WriteFileAtomic((sub / "jobs.json").string(), ids.dump(2) + "\n");
  const std::string both = array_job.empty() ? final_job : array_job + "," + final_job;
  out << "submitted ";
  if (tasks > 0) {
    out << n << " of " << total_cells << " cells as array job " << array_job << " (" << tasks
        << " tasks, " << per_task << ") and " << jobs.final_name << " job " << final_job
        << " (runs after the array, whatever its outcome)\n";
  } else {
    out << jobs.final_name << " job " << final_job << " (every cell is recorded already)\n";
  }
  out << "  follow:   squeue -j " << both << "   (ended: sacct -j " << both
      << ", or scontrol show job " << final_job << ")\n"
      << "  logs:     " << sub.string() << "/" << (tasks > 0 ? "task-<T>.out, " : "")
      << final_log.filename().string() << "\n"
      << "  results:  " << jobs.result << " once the " << jobs.final_name
      << " job has ended; it names any cell that failed, and the same command again submits "
         "only those\n"
      << std::flush;
  if (!s.wait) return 0;
  return Follow(array_job, final_job, tasks, final_log, jobs, submitted, s, out, log);
}

int SubmitSweep(const Experiment& e, const SweepOptions& o, const SweepInvocation& inv,
                const SlurmOptions& s, std::ostream& out, std::ostream& log) {
  const std::string out_abs = (fs::path(inv.cwd) / inv.out_dir).lexically_normal().string();
  const std::string sbatch = CheckSlurm(s, out_abs);
  const std::vector<const ExperimentCell*> pending = PrepareSweep(e, o);
  if (pending.empty()) {
    std::error_code ec;
    if (!fs::exists(fs::path(inv.out_dir) / "report.html", ec)) {
      SweepOptions merge = o;
      merge.merge_only = true;
      if (!RunSweep(e, merge, log).report_written) return 1;  // said why on `log`
      out << "every cell had finished: wrote the report here\n";
    } else {
      out << "nothing to submit: every cell has finished\n";
    }
    out << "report: " << inv.out_dir << "/report.html (results.csv, regression.json, plots/)\n";
    return 0;
  }
  std::vector<int> cells;
  for (const ExperimentCell* c : pending) cells.push_back(c->index);
  std::string sweep = "sweep " + ShellQuote(inv.experiment) + " --out " + ShellQuote(inv.out_dir);
  if (inv.quick) sweep += " --quick";
  if (!inv.set_file.empty()) sweep += " --set-file " + ShellQuote(inv.set_file);
  SlurmJobs jobs;
  jobs.tool = "sweep";
  jobs.job_name = "silbench-" + e.name;
  jobs.cwd = inv.cwd;
  jobs.silbench = inv.silbench;
  jobs.cells_command = sweep + " --cells \"$cells\" --no-report --jobs \"$cpus\"";
  jobs.final_command =
      sweep +
      " --merge --slurm-tasks \"$cells_txt\" ${array_job:+--slurm-array-job \"$array_job\"}";
  jobs.final_name = "merge";
  jobs.final_what =
      "The merge, run after the array job (its id as $1): the report once every cell\n"
      "# is there, otherwise each missing cell with its array task's state (exit 1).";
  jobs.result = inv.out_dir + "/report.html";
  jobs.result_path = out_abs + "/report.html";
  return SubmitSlurmJobs(jobs, cells, static_cast<int>(e.cells.size()), out_abs, sbatch, s, out,
                         log);
}

}  // namespace silbench::experiments
