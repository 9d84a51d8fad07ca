#include "silbench/experiments/sweep/slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"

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

// The directories of PATH, in order.
std::vector<std::string> PathDirs() {
  std::vector<std::string> dirs;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) dirs.push_back(dir.empty() ? "." : dir);
  return dirs;
}

// `name`'s full path on PATH, or "" when it is not there.
std::string FindOnPath(const std::string& name) {
  for (const std::string& dir : PathDirs()) {
    const std::string p = dir + "/" + name;
    if (::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p)) return p;
  }
  return "";
}

struct ProgramResult {
  int status = -1;  // exit status; -1: it could not be started or died of a signal
  std::string out, err;
};

// Runs argv[0] (looked up on PATH) with its output captured; stdin is /dev/null.
ProgramResult RunProgram(const std::vector<std::string>& argv) {
  ProgramResult r;
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0) return r;
  if (::pipe(err_pipe) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::execvp(args[0], args.data());
    const std::string msg = "cannot run " + argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = ::write(2, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    r.err = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds) {
    if (f.fd >= 0) ::close(f.fd);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

struct SbatchOption {
  std::string key, value;  // value empty: a flag ("exclusive")
  bool has_value = false;
  std::string Line() const { return "#SBATCH --" + key + (has_value ? "=" + value : ""); }
};

// --slurm-opt KEY[=VALUE]: long sbatch option names only, none of those silbench sets itself,
// nor an abbreviation of one (sbatch takes unique prefixes: "arr" is --array), and values that
// an #SBATCH line carries as they are (sbatch splits those lines at blanks, ends them at '#').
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

// A path Slurm's #SBATCH lines and file name patterns carry as it is.
void CheckSlurmPath(const std::string& what, const std::string& path) {
  if (path.find_first_of(" \t\n\r'\"\\%#") != std::string::npos) {
    throw InputError("--slurm", "--slurm", 0,
                     what + " '" + path +
                         "' holds a blank, quote, backslash, '#' or '%', which sbatch's #SBATCH "
                         "lines and log name patterns cannot carry; choose another");
  }
}

// squeue's lines for these jobs ("12_3 RUNNING", "12_[4-8] PENDING"); empty when none is queued
// or running any more. `*answered` false: squeue failed otherwise (the controller did not
// answer, say), so nothing is known.
std::vector<std::string> Queued(const std::vector<std::string>& jobs, bool* answered = nullptr) {
  std::string list;
  for (const std::string& j : jobs) list += (list.empty() ? "" : ",") + j;
  const ProgramResult r = RunProgram({"squeue", "--noheader", "--jobs=" + list, "--format=%i %T"});
  std::vector<std::string> lines;
  if (answered) *answered = r.status == 0 || r.err.find("Invalid job id") != std::string::npos;
  if (r.status != 0) return lines;  // "Invalid job id specified": all of them have ended
  std::stringstream ss(r.out);
  std::string line;
  while (std::getline(ss, line)) {
    if (!Trim(line).empty()) lines.push_back(Trim(line));
  }
  return lines;
}

// Refuses a submission while an earlier one into the same folder is still queued or running
// (its cells would run twice).
void CheckNoActiveSubmission(const fs::path& slurm_dir) {
  std::error_code ec;
  if (!fs::is_directory(slurm_dir, ec) || FindOnPath("squeue").empty()) return;
  for (const auto& entry : fs::directory_iterator(slurm_dir, ec)) {
    const fs::path jobs_file = entry.path() / "jobs.json";
    if (!fs::exists(jobs_file, ec)) continue;
    std::vector<std::string> ids;
    try {
      const json j = json::parse(io::ReadFile(jobs_file.string()));
      for (const auto& [key, value] : j.items()) {
        if (key.size() > 4 && key.substr(key.size() - 4) == "_job")
          ids.push_back(value.get<std::string>());
      }
    } catch (const std::exception&) {
      continue;  // not ours, or half-written by a submission that died: nothing to wait for
    }
    if (ids.empty()) continue;
    std::string spaced, commas;
    for (const std::string& id : ids) {
      spaced += (spaced.empty() ? "" : " ") + id;
      commas += (commas.empty() ? "" : ",") + id;
    }
    bool answered = false;
    const bool queued = !Queued(ids, &answered).empty();
    if (!answered) {
      throw InputError("--slurm", "--slurm", 0,
                       "squeue did not answer, so whether " + entry.path().filename().string() +
                           " of this folder (jobs " + spaced +
                           ") is still queued cannot be told; submitting now could run its cells "
                           "twice: try again when `squeue -j " +
                           commas + "` answers");
    }
    if (!queued) continue;
    throw InputError("--slurm", "--slurm", 0,
                     entry.path().filename().string() + " of this folder (jobs " + spaced +
                         ") is still queued or running: wait for it to end (squeue -j " + commas +
                         "), or cancel it (scancel " + spaced + "), then submit again");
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

// Counts the array's tasks in squeue's lines ("12_3", "12_[4-8,10]", "12_[0-99%4]").
int CountTasks(const std::string& id) {
  const std::size_t open = id.find('[');
  if (open == std::string::npos) return 1;
  std::string inner = id.substr(open + 1, id.find(']') - open - 1);
  inner = inner.substr(0, inner.find('%'));
  int n = 0;
  std::stringstream ss(inner);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const std::size_t dash = part.find('-');
    n += dash == std::string::npos
             ? 1
             : std::atoi(part.c_str() + dash + 1) - std::atoi(part.c_str()) + 1;
  }
  return n;
}

// --wait: squeue until both jobs have left the queue, with a progress line; then the final
// job's verdict and its log.
// The progress lines go to `log` (stderr, the terminal `progress` was decided on).
int Follow(const std::string& array_job, const std::string& final_job, int tasks,
           const fs::path& final_log, const SlurmJobs& jobs, fs::file_time_type submitted,
           const SlurmOptions& s, std::ostream& out, std::ostream& log) {
  std::string last;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> ids = {final_job};
  if (!array_job.empty()) ids.insert(ids.begin(), array_job);
  const std::string final_what = final_log.stem().string() + " job " + final_job;
  for (int unanswered = 0;;) {
    int running = 0, pending = 0;
    std::string final_state = "done";
    bool answered = false;
    const std::vector<std::string> queued = Queued(ids, &answered);
    if (!answered && ++unanswered < 30) {  // the controller may be restarting: try for a while
      std::this_thread::sleep_for(std::chrono::seconds(std::max(1, s.poll_s)));
      continue;
    }
    unanswered = 0;
    for (const std::string& line : queued) {
      const std::string id = line.substr(0, line.find(' '));
      const std::string state = line.substr(line.find(' ') + 1);
      if (id == final_job) {
        final_state = state == "PENDING" ? "waiting" : state == "RUNNING" ? "running" : state;
        continue;
      }
      (state == "PENDING" ? pending : running) += CountTasks(id);
    }
    const int seconds = static_cast<int>(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::ostringstream now;
    now << "slurm: ";
    if (!array_job.empty()) {
      now << "array job " << array_job << ": " << tasks - running - pending << "/" << tasks
          << " tasks ended, " << running << " running, " << pending << " pending; ";
    }
    now << final_what << ": " << final_state;
    if (s.progress) {
      log << "\r" << now.str() << " (" << seconds << " s)   " << std::flush;
    } else if (now.str() != last) {
      log << now.str() << " (" << seconds << " s)\n" << std::flush;
    }
    last = now.str();
    if (final_state == "done" && running + pending == 0) break;
    std::this_thread::sleep_for(std::chrono::seconds(std::max(1, s.poll_s)));
  }
  if (s.progress) log << "\n";
  bool ok = false;
  std::string state = SlurmJobState(final_job, &ok);
  if (state.rfind("unknown", 0) == 0) {
    // No accounting and past MinJobAge: judge by what the final job writes.
    std::error_code ec;
    ok = fs::exists(jobs.result_path, ec) && fs::last_write_time(jobs.result_path, ec) >= submitted;
    state += ok ? "; it wrote " + jobs.result_path : "; " + jobs.result_path + " was not written";
  }
  out << final_what << ": " << state << "; its log, " << final_log.string() << ":\n";
  std::error_code ec;
  if (fs::exists(final_log, ec)) out << io::ReadFile(final_log.string());
  out << std::flush;
  return ok ? 0 : 1;
}

}  // namespace

std::string SlurmJobState(const std::string& job, bool* ended_ok) {
  if (ended_ok) *ended_ok = false;
  std::string state, exit_code;
  if (!FindOnPath("sacct").empty()) {
    const ProgramResult r =
        RunProgram({"sacct", "-n", "-P", "-X", "-j", job, "-o", "State,ExitCode"});
    const std::string line = Trim(r.out.substr(0, r.out.find('\n')));
    if (r.status == 0 && line.find('|') != std::string::npos) {
      state = line.substr(0, line.find('|'));
      exit_code = line.substr(line.find('|') + 1);
    }
  }
  if (state.empty() && !FindOnPath("scontrol").empty()) {
    // Without accounting storage, scontrol still knows a job for MinJobAge (300 s by default).
    const ProgramResult r = RunProgram({"scontrol", "-o", "show", "job", job});
    std::stringstream ss(r.out);
    std::string word;
    while (r.status == 0 && ss >> word) {
      if (word.rfind("JobState=", 0) == 0) state = word.substr(9);
      if (word.rfind("ExitCode=", 0) == 0) exit_code = word.substr(9);
    }
  }
  if (state.empty()) return "unknown (neither sacct nor scontrol knows job " + job + ")";
  if (ended_ok) *ended_ok = state == "COMPLETED" && exit_code == "0:0";
  return state + (exit_code.empty() ? "" : ", exit " + exit_code);
}

DescribeMissingCell SlurmMissingCells(const std::string& cells_txt, const std::string& array_job) {
  auto task_of = std::make_shared<std::map<int, int>>();  // cell index -> array task
  std::stringstream ss(io::ReadFile(cells_txt));
  std::string line;
  for (int task = 0; std::getline(ss, line); ++task) {
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      char* end = nullptr;
      const long c = std::strtol(cell.c_str(), &end, 10);
      if (cell.empty() || *end != '\0' || c < 0) {
        throw InputError(cells_txt, "cells", task + 1,
                         "expected comma-separated cell indices, got '" + line + "'");
      }
      (*task_of)[static_cast<int>(c)] = task;
    }
  }
  const fs::path sub = fs::path(cells_txt).parent_path();
  auto states = std::make_shared<std::map<int, std::pair<std::string, bool>>>();
  return [task_of, states, sub, array_job](const ExperimentCell& cell) {
    MissingCellInfo info;
    const auto t = task_of->find(cell.index);
    if (t == task_of->end()) {
      info.text = "not in this submission (" + sub.string() + "/cells.txt)";
      return info;
    }
    const int task = t->second;
    const std::string log = (sub / ("task-" + std::to_string(task) + ".out")).string();
    if (array_job.empty()) {
      info.text = "array task " + std::to_string(task) + " (job id not given); log " + log;
      return info;
    }
    auto& state = (*states)[task];
    if (state.first.empty()) {
      state.first = SlurmJobState(array_job + "_" + std::to_string(task), &state.second);
    }
    info.text = "array task " + std::to_string(task) + " (job " + array_job + "_" +
                std::to_string(task) + "): " + state.first + "; log " + log;
    info.ran_ok = state.second;
    return info;
  };
}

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
