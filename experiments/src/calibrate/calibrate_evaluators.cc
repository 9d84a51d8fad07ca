// The two evaluators of silbench calibrate: replays of the recorded passes (when every fitted key
// acts after the detector) and full runs of every cell per evaluation, kept in evaluations.csv
// for a resumed calibration; the cells are scored on the worker processes.
#include <algorithm>
#include <cstddef>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "calibrate/calibrate_internal.h"
#include "silbench/experiments/workers/worker_pool.h"
#include "silbench/io/output_dir.h"

namespace silbench::experiments {
namespace {

// Scores of `n` cells computed by `score(i)` on up to `jobs` worker processes (0: one per core);
// the scores reach the parent through shared memory.
std::vector<CellScore> ScoreInWorkers(std::size_t n, int jobs,
                                      const std::function<std::string(std::size_t)>& name,
                                      const std::function<CellScore(std::size_t)>& score) {
  void* memory = MapSharedMemory(n * sizeof(CellScore));
  auto* shared = new (memory) CellScore[n];
  WorkerPoolOptions pool;
  pool.workers = std::min<int>(jobs > 0 ? jobs : AvailableCores(), static_cast<int>(n));
  pool.stop_on_failure = true;
  pool.name = [&](int t) { return name(static_cast<std::size_t>(t)); };
  const WorkerPoolResult ran = RunWorkerPool(static_cast<int>(n), pool, [&](int t) {
    shared[static_cast<std::size_t>(t)] = score(static_cast<std::size_t>(t));
  });
  std::vector<CellScore> out(shared, shared + n);
  UnmapSharedMemory(memory, n * sizeof(CellScore));
  if (!ran.failed.empty()) throw std::runtime_error("a cell's run failed; see above");
  return out;
}

class ReplayEvaluator final : public Evaluator {
 public:
  ReplayEvaluator(const Experiment& e, const CalibrateOptions& o,
                  const std::vector<MatchedCell>& cells,
                  std::vector<bench::BenchRecording> recordings)
      : e_(e), o_(o), cells_(cells), recordings_(std::move(recordings)) {}

  std::vector<CellScore> Uncalibrated() override { return Run(o_.set); }

 protected:
  std::vector<CellScore> Compute(const std::vector<double>& x) override {
    return Run(EvaluationOverrides(o_, x));
  }

 private:
  // In this process when one evaluation is quick (forking costs more), else on the worker
  // processes (forked with the recordings in memory). The scores are the same either way.
  std::vector<CellScore> Run(const std::vector<std::string>& overrides) {
    auto score = [&](std::size_t i) {
      const bench::TubeBenchConfig config = ConfigForCell(e_, *cells_[i].cell, o_.quick, overrides);
      return ScoreOf(bench::ReplayBench(config, recordings_[i]).summary);
    };
    if (o_.jobs == 1 || AvailableCores() == 1 || serial_s_ < 0.5) {
      const auto t0 = Clock::now();
      std::vector<CellScore> out;
      for (std::size_t i = 0; i < cells_.size(); ++i) out.push_back(score(i));
      if (serial_s_ < 0.0) serial_s_ = Since(t0);
      return out;
    }
    return ScoreInWorkers(
        cells_.size(), o_.jobs, [&](std::size_t i) { return "cell " + cells_[i].cell->key; },
        score);
  }

  const Experiment& e_;
  const CalibrateOptions& o_;
  const std::vector<MatchedCell>& cells_;
  std::vector<bench::BenchRecording> recordings_;
  double serial_s_ = -1.0;  // the first evaluation's time in this process
};

// Full runs of every cell per evaluation; each cell's score goes to the parent through shared
// memory and into the cache file.
class SimulateEvaluator final : public Evaluator {
 public:
  SimulateEvaluator(const Experiment& e, const CalibrateOptions& o,
                    const std::vector<MatchedCell>& cells, std::string cache_path)
      : e_(e), o_(o), cells_(cells), cache_path_(std::move(cache_path)) {
    std::ifstream in(cache_path_);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      std::string key;
      std::size_t cell = 0;
      CellScore s;
      char sep = 0;
      if (!std::getline(ss, key, ',')) continue;
      if (!(ss >> cell >> sep >> s.triggered >> sep >> s.total >> sep >> s.measured >> sep >>
            s.ptrig >> sep >> s.err_m >> sep >> s.t_s) ||
          cell >= cells_.size()) {
        continue;  // a torn last line of an interrupted run
      }
      auto& row = cache_[key];
      row.resize(cells_.size());
      row[cell] = s;
      ++have_[key];
    }
  }

  std::vector<CellScore> Uncalibrated() override { return Run("uncalibrated", o_.set); }

 protected:
  std::vector<CellScore> Compute(const std::vector<double>& x) override {
    std::string key;  // the keys with their values: a fit of other keys never reads these
    for (std::size_t i = 0; i < x.size(); ++i) {
      key += (i ? " " : "") + o_.fit[i].key + "=" + Exact(x[i]);
    }
    return Run(key, EvaluationOverrides(o_, x));
  }

 private:
  std::vector<CellScore> Run(const std::string& key, const std::vector<std::string>& overrides) {
    if (have_[key] == static_cast<int>(cells_.size())) return cache_[key];
    const std::size_t n = cells_.size();
    const std::vector<CellScore> out = ScoreInWorkers(
        n, o_.jobs, [&](std::size_t i) { return "cell " + cells_[i].cell->key; },
        [&](std::size_t i) {
          const bench::TubeBenchConfig config =
              ConfigForCell(e_, *cells_[i].cell, o_.quick, overrides);
          return ScoreOf(bench::RunBench(config).summary);
        });
    std::ostringstream lines;
    for (std::size_t i = 0; i < n; ++i) {
      const CellScore& s = out[i];
      lines << key << ',' << i << ',' << s.triggered << ',' << s.total << ',' << s.measured << ','
            << Exact(s.ptrig) << ',' << Exact(s.err_m) << ',' << Exact(s.t_s) << '\n';
    }
    std::ofstream(cache_path_, std::ios::app) << lines.str();
    io::FsyncFile(cache_path_);
    cache_[key] = out;
    have_[key] = static_cast<int>(n);
    return out;
  }

  const Experiment& e_;
  const CalibrateOptions& o_;
  const std::vector<MatchedCell>& cells_;
  std::string cache_path_;
  std::map<std::string, std::vector<CellScore>> cache_;
  std::map<std::string, int> have_;
};

}  // namespace

CellScore ScoreOf(const bench::RunSummary& s) {
  return {s.triggered, s.total, s.measured, s.ptrig, s.err_mean_m, s.t_mean_s};
}

std::unique_ptr<Evaluator> MakeReplayEvaluator(const Experiment& e, const CalibrateOptions& o,
                                               const std::vector<MatchedCell>& cells,
                                               std::vector<bench::BenchRecording> recordings) {
  return std::make_unique<ReplayEvaluator>(e, o, cells, std::move(recordings));
}

std::unique_ptr<Evaluator> MakeSimulateEvaluator(const Experiment& e, const CalibrateOptions& o,
                                                 const std::vector<MatchedCell>& cells,
                                                 const std::string& cache_path) {
  return std::make_unique<SimulateEvaluator>(e, o, cells, cache_path);
}

}  // namespace silbench::experiments
