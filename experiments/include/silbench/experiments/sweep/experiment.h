// Experiment files (YAML): a scene, fixed overrides, and a grid (or list) of values over any scene
// keys. Each point of the grid, times `repeats`, is a cell: an independent, deterministic bench
// run with its own seed derived from the cell's key. See experiments/table5.yaml for the format.
//
// Every error is an InputError naming the experiment file, the key and the line; values that the
// scene rejects (unknown key, out of range) are reported at the experiment line that set them.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct ExperimentParam {
  std::string key;    // dotted scene key, e.g. belt.speed
  std::string value;  // the YAML scalar as written, e.g. 0.5
  int line = 0;       // where it was given in the experiment file
  std::string file;   // or in this file (a --set-file); empty: the experiment file
};

struct ExperimentCell {
  int index = 0;                        // position in the sweep (grid order)
  std::vector<ExperimentParam> params;  // the grid values of this cell, in grid-key order
  int repeat = 0;
  std::string key;   // canonical: "k1=v1 k2=v2 repeat=r"
  std::string slug;  // a file name made of the key
  std::uint64_t seed = 0;
};

// One row of a reference table (the paper's Table 5 layout).
struct ReferenceRow {
  double d_cm = 0.0, v_mps = 0.0;
  int triggered = 0, total = 0;
  double ptrig_pct = 0.0, err_cm = 0.0, t_ms = 0.0;
};

// A named set of scene overrides (`variants:`): crossed with the grid as its first, slowest key
// `variant`, and paired (its cells run the same tubes and noise as the other variants'). The
// first variant is the reference the report's error budget compares the others with.
struct ExperimentVariant {
  std::string name;
  std::vector<ExperimentParam> overrides;
  int line = 0;
};
constexpr const char* kVariantKey = "variant";

struct Experiment {
  std::string path;  // as given
  std::string text;  // the file's bytes (copied into the report)
  std::string name;
  std::string description;
  std::string scene_path;  // resolved against the experiment file's folder
  std::uint64_t seed = 1;
  int targets = 10;       // per cell (targets.count)
  int quick_targets = 3;  // with --quick
  int repeats = 1;
  std::vector<ExperimentParam> fixed;  // `set:`, applied to every cell
  std::vector<std::string> grid_keys;  // the swept keys, in file order
  // `paired:` grid keys left out of the cell seeds, so cells that differ only in them run the
  // same tubes, placements and noise (a paired comparison of, say, two detectors).
  std::vector<std::string> paired;
  std::vector<ExperimentVariant> variants;  // empty: no `variant` key
  std::vector<ExperimentCell> cells;
  std::vector<ReferenceRow> reference;
  std::string reference_path;  // optional CSV (d_cm, v_mps, triggered, total, ptrig_pct, err_cm,
                               // t_ms) to compare with; resolved like scene_path; empty: none
};

// Reads a reference CSV: '#' comment lines, a header naming at least d_cm, v_mps, triggered,
// total, ptrig_pct, err_cm, t_ms (any order), then one row per cell. Throws InputError naming
// the file and line.
std::vector<ReferenceRow> ReadReferenceTable(const std::string& path);

// Parses and checks an experiment file; also loads the scene once per cell so that every value is
// known to be valid before anything runs. Throws InputError.
Experiment LoadExperiment(const std::string& path);

// Adds a --set-file's overrides (scene_loader.h, ReadSetFile) to the experiment's fixed ones,
// after its own `set:` (so they win). Throws InputError naming the file.
void AddSetFile(const std::string& path, Experiment* experiment);

// The scene config of one cell: the scene file with the fixed and the cell's overrides,
// targets.count = targets (or quick_targets), then `extra` ("key=value", applied last) and the
// cell's seed. Throws InputError.
bench::TubeBenchConfig ConfigForCell(const Experiment& experiment, const ExperimentCell& cell,
                                     bool quick, const std::vector<std::string>& extra = {});

// FNV-1a, 64 bit: the hash that turns a cell key into its seed stream (fixed forever).
std::uint64_t Fnv1a64(const std::string& text);

}  // namespace silbench::experiments
