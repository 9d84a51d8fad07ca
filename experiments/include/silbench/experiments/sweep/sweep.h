// `silbench sweep`: every cell of an experiment as an independent, deterministic bench run, in
// parallel worker processes, resumable, then the sweep's results and report.
//
// Layout of the output folder:
//   sweep.json            what this folder holds (experiment and scene digests, build, --quick);
//                         a different experiment is refused rather than mixed in
//   cells/<slug>/         one finished cell: cell.json (parameters, seed, summary, per-target
//                         values), targets.csv, trace.png. Written into
//                         cells/.tmp-<slug>-<host>-<pid> (every file fsync'ed), then renamed into
//                         place: a cell is there completely or not at all
//   results.csv, regression.json, report.html, plots/*.png, experiment.yaml, MANIFEST.sha256
//                         built from the cell files alone once every cell is there, so a resumed
//                         sweep and an uninterrupted one give the same bytes
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "silbench/experiments/loop/bench_run.h"
#include "silbench/experiments/sweep/experiment.h"

namespace silbench::experiments {

struct SweepOptions {
  std::string out_dir;
  int jobs = 0;  // worker processes; 0: one per core
  bool quick = false;
  int shard_index = 0;  // run only cells with index % shard_count == shard_index (array jobs)
  int shard_count = 1;
  bool progress = false;  // a progress line on stderr
};

struct SweepOutcome {
  int cells = 0;    // in the experiment (or in this shard)
  int skipped = 0;  // already finished in the output folder
  int ran = 0;
  int failed = 0;
  bool report_written = false;
  std::int64_t frames = 0;  // frames simulated by this invocation (calibration included)
  RunTiming timing;         // summed over the cells this invocation ran
  double wall_s = 0.0;
};

// Throws InputError for bad options or an output folder that holds something else, before
// anything is written. Cells that fail are reported on `log` and counted; the report is written
// only when every cell of the experiment has finished.
SweepOutcome RunSweep(const Experiment& experiment, const SweepOptions& options, std::ostream& log);

}  // namespace silbench::experiments
