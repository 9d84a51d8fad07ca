// What `--slurm` asks the queue: squeue for what is still queued or running (an earlier
// submission of the folder, the jobs --wait follows), sacct or scontrol for how a job ended.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/progress_line.h"
#include "sweep/slurm_internal.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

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

}  // namespace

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

int Follow(const std::string& array_job, const std::string& final_job, int tasks,
           const fs::path& final_log, const SlurmJobs& jobs, fs::file_time_type submitted,
           const SlurmOptions& s, std::ostream& out, std::ostream& log) {
  std::string last;
  io::ProgressLine progress(s.progress);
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
    const int seconds = static_cast<int>(progress.elapsed_s());
    std::ostringstream now;
    now << "slurm: ";
    if (!array_job.empty()) {
      now << "array job " << array_job << ": " << tasks - running - pending << "/" << tasks
          << " tasks ended, " << running << " running, " << pending << " pending; ";
    }
    now << final_what << ": " << final_state;
    if (s.progress) {
      progress.Print("%s (%d s)", now.str().c_str(), seconds);
    } else if (now.str() != last) {
      log << now.str() << " (" << seconds << " s)\n" << std::flush;
    }
    last = now.str();
    if (final_state == "done" && running + pending == 0) break;
    std::this_thread::sleep_for(std::chrono::seconds(std::max(1, s.poll_s)));
  }
  progress.End();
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

}  // namespace silbench::experiments
