// `silbench picking`: N seeded litchi clusters, each settled under gravity, seen by the stereo
// rig and the RGB-D camera; the picking-point methods run on the images and are scored against
// the true picking point P' (in pixels, and in metres after stereo matching and triangulation,
// and through the RGB-D depth). Writes clusters.csv (one row per cluster and method),
// summary.json and, with images, images/cluster_NNN.png.
#pragma once

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/perception/picking/picking_config.h"

namespace silbench::experiments {

struct PickingJobOptions {
  std::string out_dir;
  int clusters = 10;
  std::string method = "all";  // kmeans_harris, midline, normals, both or all (ParsePickingMethods)
  bool images = false;
  bool progress = false;
  // Worker processes (0: one per core); clusters run in parallel only with out_dir. The files
  // do not depend on it.
  int jobs = 1;
};

// Runs the clusters and returns their records; writes the outputs when out_dir is set (and, with
// `fruits`, hands back the fruit localisation). Throws InputError for bad options before anything
// is written.
// std::runtime_error when a worker fails (the stereo calibration or a cluster); nothing is written
// then.
std::vector<bench::PickingRecord> RunPickingJob(const bench::LitchiBenchConfig& config,
                                                const PickingJobOptions& options, std::ostream& log,
                                                bench::FruitLocalisation* fruits = nullptr);

// "kmeans_harris", "midline", "normals", "both" (the first two) or "all"; InputError (key
// --method) for anything else.
std::vector<perception::PickingMethod> ParsePickingMethods(const std::string& text);

}  // namespace silbench::experiments
