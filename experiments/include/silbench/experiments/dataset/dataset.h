// `silbench dataset`: labelled synthetic training images from either bench, in layouts that
// training tools read unmodified (YOLO/Ultralytics, COCO, MOTChallenge), with instance masks,
// depth, per-image metadata and a manifest of every file's SHA-256 (`silbench verify`).
//
// Work is split into units: a sequence on the tube bench (one simulated belt run, randomised
// once, `dataset.frames_per_sequence` frames) or a cluster on the litchi bench (one settled
// cluster, `dataset.views_per_cluster` views, each randomised). A unit's seed is
// StreamSeed(scene seed, "dset", unit), so a unit's files do not depend on which worker made
// them: the same seed gives the same bytes with any --jobs. Splits are assigned per unit (frames
// of one belt run never straddle train and val).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct DatasetScene {
  std::string path;                    // the scene file as given on the command line
  std::string text;                    // its bytes, read once (each unit reloads them)
  std::string base_dir;                // its folder (relative names in it resolve there)
  std::vector<std::string> overrides;  // --set key=value, in order
  bool litchi = false;
  bench::TubeBenchConfig tube;
  bench::LitchiBenchConfig litchi_config;
  std::uint64_t seed() const { return litchi ? litchi_config.seed : tube.seed; }
  const bench::DatasetConfig& dataset() const {
    return litchi ? litchi_config.dataset : tube.dataset;
  }
};

// Loads a scene of either bench (its `bench` key); InputError naming file, key and line.
DatasetScene LoadDatasetScene(const std::string& path, const std::vector<std::string>& overrides,
                              std::optional<std::uint64_t> seed);

struct DatasetOptions {
  std::string out_dir;
  int images = 100;                          // 1 .. 1000000
  std::vector<double> split{0.8, 0.1, 0.1};  // train, val, test; sums to 1
  int jobs = 0;                              // worker processes; 0: one per core
  bool progress = false;                     // a progress line on stderr
};

struct DatasetOutcome {
  int images = 0;
  int units = 0;
  int labels = 0;  // label lines written
  double wall_s = 0.0;
};

// "0.8,0.1,0.1" -> {0.8, 0.1, 0.1}; InputError (key --split) unless three fractions in [0, 1]
// summing to 1 with a train share > 0.
std::vector<double> ParseSplit(const std::string& text);

// Writes the dataset into options.out_dir (new or empty; it appears complete or not at all).
// InputError for bad options (--images, --jobs, --split, --out) before anything is written;
// std::runtime_error when a unit or the worker pool fails (nothing is written then).
DatasetOutcome RunDataset(const DatasetScene& scene, const DatasetOptions& options,
                          std::ostream& log);

// Recomputes every file's SHA-256 against DIR/manifest.json; prints one line per modified,
// missing or unexpected file and returns how many there were. InputError when DIR has no
// readable manifest.
int VerifyDataset(const std::string& dir, std::ostream& out);

}  // namespace silbench::experiments
