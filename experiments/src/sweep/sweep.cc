#include "silbench/experiments/sweep/sweep.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>

#include "silbench/core/errors.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/report/trace_plot.h"
#include "silbench/experiments/sweep/sweep_report.h"
#include "silbench/experiments/workers/worker_pool.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

// Counters the worker processes share with the parent (an anonymous shared mapping).
struct SharedCounters {
  std::atomic<std::int64_t> frames{0};
  std::atomic<std::int64_t> physics_ns{0};
  std::atomic<std::int64_t> render_ns{0};
  std::atomic<std::int64_t> perception_ns{0};
};
static_assert(std::atomic<std::int64_t>::is_always_lock_free, "shared counters need lock-free");

// What sweep.json records: a resumed sweep must be the same experiment, scene, size and build.
std::string Fingerprint(const Experiment& e, bool quick) {
  json j;
  j["format"] = "silbench-sweep-1";
  j["experiment"] = e.name;
  j["experiment_sha256"] = io::Sha256Hex(e.text);
  j["scene_sha256"] = io::Sha256Hex(io::ReadFile(e.scene_path));
  j["quick"] = quick;
  j["targets_per_cell"] = quick ? e.quick_targets : e.targets;
  j["cells"] = e.cells.size();
  json from_files = json::array();  // --set-file overrides change every cell
  for (const ExperimentParam& p : e.fixed) {
    if (!p.file.empty()) from_files.push_back(p.key + "=" + p.value);
  }
  if (!from_files.empty()) j["set_file"] = from_files;
  json variant_files = json::array();  // variants' {set_file: FILE} values
  for (const ExperimentVariant& v : e.variants) {
    for (const ExperimentParam& p : v.overrides) {
      if (!p.file.empty()) variant_files.push_back(v.name + ": " + p.key + "=" + p.value);
    }
  }
  if (!variant_files.empty()) j["variant_set_files"] = variant_files;
  j["build"] = BuildGitCommit();
  return j.dump(2) + "\n";
}

// Frames a cell will take, roughly (for the time-left estimate only).
double ExpectedFrames(const bench::TubeBenchConfig& c) {
  auto pass = [&](int n, double v) {
    v = std::max(v, 0.02);
    const sim::TargetsConfig& t = c.rig.world.targets;
    return ((std::abs(t.first_x) + (n - 1) * t.spacing) / v + 1.5) * c.rig.camera.fps;
  };
  double frames = pass(c.rig.world.targets.count, c.rig.world.belt.speed);
  if (c.calibration.passes > 0) {
    frames += pass(c.calibration.passes, c.calibration.speed);
  }
  return frames;
}

std::string Duration(double s) {
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(std::fmod(s, 3600) / 60));
  } else if (s >= 60) {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s / 60),
                  static_cast<int>(std::fmod(s, 60)));
  } else {
    std::snprintf(buf, sizeof(buf), "%ds", static_cast<int>(s));
  }
  return buf;
}

json CellJson(const Experiment& e, const ExperimentCell& cell, const bench::TubeBenchConfig& c,
              const bench::BenchRunResult& r, bool quick) {
  json j;
  j["experiment"] = e.name;
  j["cell"] = cell.index;
  j["key"] = cell.key;
  json params = json::object();
  for (const ExperimentParam& p : cell.params) params[p.key] = p.value;
  j["params"] = params;
  j["repeat"] = cell.repeat;
  j["seed"] = cell.seed;
  j["quick"] = quick;
  j["d_m"] = c.rig.world.targets.tube.diameter;
  j["v_mps"] = c.rig.world.belt.speed;
  const bench::RunSummary& s = r.summary;
  json summary = json::object();  // sorted by name, as every cell file's keys
  bench::VisitTriggerSummary(s,
                             [&summary](const char* name, auto value) { summary[name] = value; });
  j["summary"] = summary;
  // A stack that reports no tracks (events mode) has no tracking scores: left out (empty).
  if (s.tracks_scored) {
    for (const auto& [name, value] : bench::TrackingSummaryValues(s)) j["summary"][name] = value;
  }
  json targets = json::array();
  for (const bench::TargetRecord& t : r.targets) {
    if (!t.passed) continue;
    targets.push_back({{"id", t.id},
                       {"d_m", t.diameter_m},
                       {"v_mps", t.v_mps},
                       {"triggered", t.triggered},
                       {"measured", t.measured},
                       {"l1_m", t.l1_m},
                       {"l2_m", t.l2_m},
                       {"err_m", t.err_m},
                       {"t_s", t.t_s}});
  }
  j["targets"] = targets;
  j["renderer"] = r.renderer;
  return j;
}

// One cell, in a worker process: run, write into a temporary folder, rename into place.
void RunCell(const Experiment& e, const ExperimentCell& cell, bool quick, const fs::path& cells_dir,
             SharedCounters* counters) {
  const bench::TubeBenchConfig config = ConfigForCell(e, cell, quick);
  bench::BenchRunOptions options;
  options.on_any_frame = [counters] { counters->frames.fetch_add(1); };
  const bench::BenchRunResult r = bench::RunBench(config, options);

  const fs::path tmp = cells_dir / (".tmp-" + cell.slug + "-" + io::TempSuffix());
  fs::remove_all(tmp);
  fs::create_directory(tmp);
  io::WriteFileSynced((tmp / "cell.json").string(),
                      CellJson(e, cell, config, r, quick).dump(2) + "\n");
  io::WriteFileSynced((tmp / "targets.csv").string(), TargetsCsv(r));
  io::WritePngRgb8((tmp / "trace.png").string(), PlotTrace(r));
  io::FsyncFile((tmp / "trace.png").string());
  io::FsyncDir(tmp.string());
  const fs::path final_dir = cells_dir / cell.slug;
  if (::rename(tmp.c_str(), final_dir.c_str()) != 0) {
    // Another process finished the same cell first (same bytes): keep its copy.
    std::error_code ec;
    fs::remove_all(tmp, ec);
    if (!fs::exists(final_dir / "cell.json")) {
      throw std::runtime_error("cannot rename " + tmp.string() + " to " + final_dir.string());
    }
  }
  io::FsyncDir(cells_dir.string());
  counters->physics_ns.fetch_add(static_cast<std::int64_t>(r.timing.physics_s * 1e9));
  counters->render_ns.fetch_add(static_cast<std::int64_t>(r.timing.render_s * 1e9));
  counters->perception_ns.fetch_add(static_cast<std::int64_t>(r.timing.perception_s * 1e9));
}

// True when `dir` holds nothing but what a sweep creating it writes first (a temporary
// sweep.json), i.e. another process is starting this sweep.
bool OnlyBeingCreated(const fs::path& dir) {
  std::error_code ec;
  bool any = false;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    any = true;
    if (entry.path().filename().string().rfind(".sweep.json.tmp-", 0) != 0) return false;
  }
  return any;
}

// Whether `pid` is a live process of this machine (a zombie is not).
bool ProcessAlive(pid_t pid) {
  if (::kill(pid, 0) != 0) return errno != ESRCH;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');
  return paren == std::string::npos || paren + 2 >= text.size() || text[paren + 2] != 'Z';
}

void PrepareOutputDir(const Experiment& e, const SweepOptions& o, const std::string& fingerprint) {
  const fs::path out(o.out_dir);
  std::error_code ec;
  if (o.out_dir.empty()) throw InputError("--out", "--out", 0, "the output folder must be given");
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) {
      throw InputError("--out", "--out", 0, "'" + o.out_dir + "' exists and is not a folder");
    }
    const fs::path marker = out / "sweep.json";
    // Another task of an array job may be creating this folder right now: give it a moment to
    // put its sweep.json in place before calling the folder foreign.
    for (int wait = 0; wait < 50 && !fs::exists(marker, ec) && OnlyBeingCreated(out); ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (fs::exists(marker, ec)) {
      if (io::ReadFile(marker.string()) != fingerprint) {
        throw InputError("--out", "--out", 0,
                         "'" + o.out_dir +
                             "' holds a sweep of another experiment, scene, size "
                             "(--quick) or build (see its sweep.json); choose a new folder");
      }
    } else if (!fs::is_empty(out, ec)) {
      throw InputError("--out", "--out", 0,
                       "'" + o.out_dir +
                           "' exists, is not empty and holds no sweep; choose a "
                           "new folder");
    }
  } else {
    io::MakeParentFolders(o.out_dir);
  }
  (void)e;
  // sweep.json first, then cells/: a folder holding anything else always has its sweep.json.
  fs::create_directories(out);
  if (!fs::exists(out / "sweep.json"))
    io::WriteFileAtomic((out / "sweep.json").string(), fingerprint);
  fs::create_directories(out / "cells");
  // Cells that were in flight when a previous sweep on this machine was killed (a process on
  // another machine sharing the folder may still be writing its own).
  const std::string mine = io::TempSuffix();
  const std::string host = mine.substr(0, mine.rfind('-') + 1);
  for (const auto& entry : fs::directory_iterator(out / "cells")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".tmp-", 0) != 0) continue;
    // ".tmp-<slug>-<host>-<pid>": host names hold no '-' (TempSuffix), so the host is the
    // field between the last two dashes.
    const std::size_t dash = name.rfind('-');
    const std::size_t before =
        dash == std::string::npos || dash == 0 ? std::string::npos : name.rfind('-', dash - 1);
    if (before == std::string::npos || name.substr(before + 1, dash - before) != host) continue;
    const long pid = std::strtol(name.c_str() + dash + 1, nullptr, 10);
    if (pid > 0 && !ProcessAlive(static_cast<pid_t>(pid))) fs::remove_all(entry.path(), ec);
  }
}

// Throws InputError for options out of range.
void CheckOptions(const Experiment& e, const SweepOptions& o) {
  if (o.jobs < 0 || o.jobs > 256) {
    throw InputError("--jobs", "--jobs", 0,
                     "must be in [1, 256] (0: one per core), got " + std::to_string(o.jobs));
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw InputError("--shard", "--shard", 0,
                     "expected I/N with 0 <= I < N, got " + std::to_string(o.shard_index) + "/" +
                         std::to_string(o.shard_count));
  }
  for (int c : o.cells) {
    if (c < 0 || c >= static_cast<int>(e.cells.size())) {
      throw InputError("--cells", "--cells", 0,
                       "cell " + std::to_string(c) + " is not in the experiment (cells 0.." +
                           std::to_string(e.cells.size() - 1) + ")");
    }
  }
}

// Whether this invocation runs `cell` (its shard, its --cells).
bool Selected(const SweepOptions& o, const ExperimentCell& cell) {
  if (cell.index % o.shard_count != o.shard_index) return false;
  return o.cells.empty() || std::count(o.cells.begin(), o.cells.end(), cell.index) > 0;
}

// Whether the cell has finished: its folder, renamed into place whole, holds its cell.json.
bool Finished(const fs::path& cells_dir, const ExperimentCell& cell) {
  return fs::exists(cells_dir / cell.slug / "cell.json");
}

// merge_only: the report when every cell is there; otherwise each missing cell on `log`. A cell
// whose run ended well but is not (yet) visible, as on NFS with attribute caching, is looked for
// again for up to a minute.
SweepOutcome Merge(const Experiment& e, const SweepOptions& o, std::ostream& log,
                   const DescribeMissingCell& describe) {
  const fs::path cells_dir = fs::path(o.out_dir) / "cells";
  SweepOutcome outcome;
  outcome.cells = static_cast<int>(e.cells.size());
  std::vector<const ExperimentCell*> missing;
  for (int attempt = 0;; ++attempt) {
    missing.clear();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(cells_dir, ec)) (void)entry;  // revalidate
    for (const ExperimentCell& cell : e.cells) {
      if (!Finished(cells_dir, cell)) missing.push_back(&cell);
    }
    bool expected = false;
    for (const ExperimentCell* cell : missing) expected |= describe && describe(*cell).ran_ok;
    if (!expected || attempt >= 30) break;
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  outcome.missing = static_cast<int>(missing.size());
  outcome.skipped = outcome.cells - outcome.missing;
  if (missing.empty()) {
    WriteSweepReport(e, o.out_dir, o.quick);
    outcome.report_written = true;
    return outcome;
  }
  for (const ExperimentCell* cell : missing) {
    log << "cell " << cell->index << " (" << cell->key << ") is missing";
    const std::string more = describe ? describe(*cell).text : std::string();
    log << (more.empty() ? "" : ": " + more) << "\n";
  }
  log << missing.size() << " of " << e.cells.size()
      << " cells are missing, so no report was written\n";
  return outcome;
}

}  // namespace

std::vector<const ExperimentCell*> PrepareSweep(const Experiment& e, const SweepOptions& o) {
  CheckOptions(e, o);
  PrepareOutputDir(e, o, Fingerprint(e, o.quick));
  const fs::path cells_dir = fs::path(o.out_dir) / "cells";
  std::vector<const ExperimentCell*> pending;
  for (const ExperimentCell& cell : e.cells) {
    if (Selected(o, cell) && !Finished(cells_dir, cell)) pending.push_back(&cell);
  }
  return pending;
}

SweepOutcome RunSweep(const Experiment& e, const SweepOptions& o, std::ostream& log,
                      const DescribeMissingCell& describe) {
  CheckOptions(e, o);
  const int jobs = o.jobs == 0 ? AvailableCores() : o.jobs;
  PrepareOutputDir(e, o, Fingerprint(e, o.quick));
  if (o.merge_only) return Merge(e, o, log, describe);
  const fs::path cells_dir = fs::path(o.out_dir) / "cells";

  SweepOutcome outcome;
  std::vector<const ExperimentCell*> pending;
  std::vector<double> expected_frames;  // per pending cell, for the time-left estimate
  double pending_frames = 0.0;
  for (const ExperimentCell& cell : e.cells) {
    if (!Selected(o, cell)) continue;
    ++outcome.cells;
    if (Finished(cells_dir, cell)) {
      ++outcome.skipped;
      continue;
    }
    pending.push_back(&cell);
    expected_frames.push_back(ExpectedFrames(ConfigForCell(e, cell, o.quick)));
    pending_frames += expected_frames.back();
  }
  log << "sweep " << e.name << ": " << outcome.cells << " cells"
      << (o.shard_count > 1
              ? " in shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)
              : std::string())
      << (o.cells.empty() ? std::string() : " of those given (--cells)") << ", " << outcome.skipped
      << " already done, " << pending.size() << " to run on "
      << std::min<std::size_t>(static_cast<std::size_t>(jobs),
                               std::max<std::size_t>(1, pending.size()))
      << " worker(s), " << (o.quick ? e.quick_targets : e.targets) << " targets per cell"
      << (o.quick ? " (--quick)" : "") << ", about " << static_cast<long long>(pending_frames)
      << " frames to simulate\n";
  log.flush();

  SharedBlock<SharedCounters> counters;
  const auto wall0 = std::chrono::steady_clock::now();
  double done_frames = 0.0;  // expected frames of the cells finished
  WorkerPoolOptions pool;
  pool.workers = jobs;
  pool.name = [&](int task) { return "cell " + pending[static_cast<std::size_t>(task)]->key; };
  int finished = 0;
  pool.on_done = [&](int task) {
    ++finished;
    done_frames += expected_frames[static_cast<std::size_t>(task)];
  };
  io::ProgressLine progress(o.progress);
  pool.on_failure = [&](int task, const std::string& how) {
    ++finished;
    done_frames += expected_frames[static_cast<std::size_t>(task)];
    progress.End();
    log << "cell " << pending[static_cast<std::size_t>(task)]->key << " failed (" << how << ")\n";
  };
  if (progress.enabled()) {
    pool.on_tick = [&] {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double frames = static_cast<double>(counters->frames.load());
      const double fps = frames / std::max(wall, 1e-9);
      const double left = std::max(0.0, pending_frames - std::max(frames, done_frames));
      const std::size_t left_cells = pending.size() - static_cast<std::size_t>(finished);
      const std::string eta =
          fps > 0.0 && frames > 0.0 ? ", about " + Duration(left / fps) + " left" : "";
      progress.Print("sweep: %d/%d cells done, %zu running, %.0f frames, %.0f frames/s%s",
                     outcome.skipped + finished, outcome.cells,
                     std::min(left_cells, static_cast<std::size_t>(jobs)), frames, fps,
                     eta.c_str());
    };
  }
  const WorkerPoolResult ran = RunWorkerPool(static_cast<int>(pending.size()), pool, [&](int task) {
    RunCell(e, *pending[static_cast<std::size_t>(task)], o.quick, cells_dir, counters.get());
  });
  progress.End();
  // A cell failed when its worker said so or when its folder is not there (said here).
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const bool reported = std::count(ran.failed.begin(), ran.failed.end(), static_cast<int>(i));
    const bool there = Finished(cells_dir, *pending[i]);
    if (!there && !reported) log << "cell " << pending[i]->key << " failed (no cell.json)\n";
    if (there && !reported) ++outcome.ran;
  }
  outcome.failed = static_cast<int>(pending.size()) - outcome.ran;
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  outcome.frames = counters->frames.load();
  outcome.timing.physics_s = static_cast<double>(counters->physics_ns.load()) * 1e-9;
  outcome.timing.render_s = static_cast<double>(counters->render_ns.load()) * 1e-9;
  outcome.timing.perception_s = static_cast<double>(counters->perception_ns.load()) * 1e-9;

  // The report needs every cell of the experiment, whichever shard ran it.
  bool all = outcome.failed == 0 && o.write_report;
  for (const ExperimentCell& cell : e.cells) all &= Finished(cells_dir, cell);
  if (all) {
    WriteSweepReport(e, o.out_dir, o.quick);
    outcome.report_written = true;
  }
  return outcome;
}

}  // namespace silbench::experiments
