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
//   slurm/submit-<K>/     what `--slurm` submitted (sweep/slurm.h); not in MANIFEST.sha256
//
// The folder may be shared by processes on several machines (array jobs on a cluster): all the
// code assumes is NFS's guarantees, i.e. that a rename within one directory is atomic and that a
// file closed on one machine is whole when opened on another. It takes no locks (no flock).
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/experiments/sweep/experiment.h"

namespace silbench::experiments {

struct SweepOptions {
  std::string out_dir;
  int jobs = 0;  // worker processes; 0: one per core
  bool quick = false;
  int shard_index = 0;  // run only cells with index % shard_count == shard_index (array jobs)
  int shard_count = 1;
  bool progress = false;     // a progress line on stderr
  std::vector<int> cells;    // run only these cell indices (an array task's share); empty: all
  bool write_report = true;  // false: leave the report to a merge step (array tasks)
  // Run nothing: write the report when every cell is there, otherwise name the missing ones.
  bool merge_only = false;
};

// What a merge knows of a missing cell's run (e.g. its Slurm array task's state).
struct MissingCellInfo {
  std::string text;     // appended to the cell's line, e.g. "array task 3 (job 12_3): FAILED"
  bool ran_ok = false;  // its run ended well, so the cell should be there: look again a while
};
using DescribeMissingCell = std::function<MissingCellInfo(const ExperimentCell& cell)>;

struct SweepOutcome {
  int cells = 0;    // in the experiment (or in this shard)
  int skipped = 0;  // already finished in the output folder
  int ran = 0;
  int failed = 0;
  int missing = 0;  // merge_only: cells of the experiment without their cell.json
  bool report_written = false;
  std::int64_t frames = 0;  // frames simulated by this invocation (calibration included)
  bench::RunTiming timing;  // summed over the cells this invocation ran
  double wall_s = 0.0;
};

// Throws InputError for bad options or an output folder that holds something else, before
// anything is written. Cells that fail are reported on `log` and counted; the report is written
// only when every cell of the experiment has finished.
// With merge_only, `describe` (may be empty) adds to each missing cell's line.
SweepOutcome RunSweep(const Experiment& experiment, const SweepOptions& options, std::ostream& log,
                      const DescribeMissingCell& describe = {});

// Checks the options, creates or resumes the output folder (sweep.json) and returns the cells of
// this invocation (shard, `cells`) that have not finished: what `--slurm` submits.
// InputError as RunSweep's for bad options or a folder that holds another experiment.
std::vector<const ExperimentCell*> PrepareSweep(const Experiment& experiment,
                                                const SweepOptions& options);

}  // namespace silbench::experiments
