// `silbench check`: a regression gate for users' CI. Runs an experiment (a sweep), a tube scene
// (one closed-loop run) or a litchi scene (the picking bench), then compares its metrics with an
// expectations file: bounds (min / max) or a baseline results file with relative and absolute
// tolerances, per metric and per cell or overall. Prints a table, writes DIR/check.json and
// optionally JUnit XML; the exit code says whether every expectation held.
//
// Expectations file (YAML; every key optional except checks):
//   targets: 5          # tube scene: tubes per run (replaces targets.count)
//   clusters: 6         # litchi scene: clusters
//   views: 2            # litchi orchard scene: trees (silbench preposition)
//   quick: true         # experiment: quick_targets per cell
//   set: [belt.speed=0.5]             # scene overrides (scenes only)
//   baseline: baselines/tube.json     # relative to this file; written by --update-baseline
//   tolerance: {relative: 0.1, absolute: 0.0}   # default for baseline checks
//   checks:
//     - {metric: ptrig, min: 0.9}                       # cell: the default for the target
//     - {metric: err_mean_m, cell: each, max: 0.02}
//     - {metric: t_mean_s, baseline: true, relative: 0.25, absolute: 0.002}
// Cells: a tube scene has one ("run", also "overall"); an experiment has its cells (by key or
// folder name), "each" (every cell, the default) and "overall" (ptrig pooled, counts summed, the
// rest averaged over cells); a litchi scene has the methods (kmeans_harris, midline; "each", the
// default) and "overall" (settled, type_b_fraction, the fruit localisation); a litchi orchard
// scene has "preposition" (the metrics of silbench preposition's summary).
#pragma once

#include <ostream>
#include <string>

namespace silbench::experiments {

struct CheckOptions {
  std::string target;  // experiment or scene file
  std::string expect;  // expectations file
  std::string out_dir;
  std::string junit;     // JUnit XML path; empty: none
  std::string set_file;  // scene overrides for the target (a --set-file); empty: none
  bool update_baseline = false;
  int jobs = 0;  // sweep workers and picking-bench workers (0: one per core)
  bool progress = false;
};

// Returns 0 when every expectation holds, 1 when any fails. InputError for bad input (a
// malformed expectations file names the key and line) before anything runs.
// std::runtime_error when an experiment's sweep had failed cells.
int RunCheck(const CheckOptions& options, std::ostream& out);

}  // namespace silbench::experiments
