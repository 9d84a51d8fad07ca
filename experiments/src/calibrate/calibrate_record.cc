// silbench calibrate's recordings (replay mode): each matched cell run once on the worker
// processes with its passes recorded up to the detector's output, checked against a replay of
// the bytes written, and kept as recordings/<slug>.cbor (recording_io.h: the format).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibrate/calibrate_internal.h"
#include "calibrate/recording_io.h"
#include "silbench/experiments/workers/worker_pool.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/progress_line.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

bool SameScores(const bench::RunSummary& a, const bench::RunSummary& b) {
  return a.triggered == b.triggered && a.total == b.total && a.measured == b.measured &&
         a.err_mean_m == b.err_mean_m && a.t_mean_s == b.t_mean_s &&
         a.false_triggers == b.false_triggers && a.mota == b.mota;
}

struct RecordCounters {
  std::atomic<std::int64_t> frames{0};
};

// One cell in a worker: run it recording, check that a replay of the written bytes gives the
// run's scores, write the recording atomically.
void RecordCell(const Experiment& e, const CalibrateOptions& o, const ExperimentCell& cell,
                const std::string& path, RecordCounters* counters) {
  const bench::TubeBenchConfig config = ConfigForCell(e, cell, o.quick, o.set);
  bench::BenchRecording rec;
  bench::BenchRunOptions ro;
  ro.on_any_frame = [counters] { counters->frames.fetch_add(1, std::memory_order_relaxed); };
  const bench::BenchRunResult live = bench::RunBench(config, ro, &rec);
  const std::string bytes = EncodeRecording(rec);
  const bench::BenchRunResult replay = bench::ReplayBench(config, DecodeRecording(bytes, path));
  if (!SameScores(live.summary, replay.summary)) {
    throw std::logic_error("the replay of cell " + cell.key + " differs from its run");
  }
  io::WriteFileAtomic(path, bytes);
}

}  // namespace

std::string RecordingPath(const std::string& dir, const ExperimentCell& cell) {
  return (fs::path(dir) / "recordings" / (cell.slug + ".cbor")).string();
}

void RecordCells(const Experiment& e, const CalibrateOptions& o,
                 const std::vector<MatchedCell>& cells, std::ostream& log) {
  std::vector<const ExperimentCell*> pending;
  for (const MatchedCell& c : cells) {
    if (!fs::exists(RecordingPath(o.out_dir, *c.cell))) pending.push_back(c.cell);
  }
  if (pending.empty()) return;
  SharedBlock<RecordCounters> counters;
  WorkerPoolOptions pool;
  pool.workers =
      std::min<int>(o.jobs > 0 ? o.jobs : AvailableCores(), static_cast<int>(pending.size()));
  pool.stop_on_failure = true;
  pool.name = [&](int t) { return "cell " + pending[static_cast<std::size_t>(t)]->key; };
  int done = 0;
  pool.on_done = [&](int) { ++done; };
  pool.on_failure = [&](int t, const std::string& how) {
    log << "cell " << pending[static_cast<std::size_t>(t)]->key << " failed (" << how << ")\n";
  };
  const auto t0 = Clock::now();
  io::ProgressLine line(o.progress, o.progress_tty);
  if (o.progress) {
    pool.on_tick = [&] {
      line.Print("calibrate: recording the cells, %d/%zu done, %lld frames, %s", done,
                 pending.size(), static_cast<long long>(counters->frames.load()),
                 Duration(Since(t0)).c_str());
    };
  }
  const WorkerPoolResult ran = RunWorkerPool(static_cast<int>(pending.size()), pool, [&](int t) {
    const ExperimentCell& cell = *pending[static_cast<std::size_t>(t)];
    RecordCell(e, o, cell, RecordingPath(o.out_dir, cell), counters.get());
  });
  line.End();
  if (!ran.failed.empty()) {
    throw std::runtime_error(std::to_string(ran.failed.size()) +
                             " cell(s) failed to record; run the same command again to retry");
  }
}

std::vector<const MatchedCell*> Unrecorded(const CalibrateOptions& o,
                                           const std::vector<MatchedCell>& cells) {
  std::vector<const MatchedCell*> missing;
  for (const MatchedCell& c : cells) {
    if (!fs::exists(RecordingPath(o.out_dir, *c.cell))) missing.push_back(&c);
  }
  return missing;
}

}  // namespace silbench::experiments
