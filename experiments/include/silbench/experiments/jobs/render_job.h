// `silbench render`: simulate the bench, render N camera frames and write them with their ground
// truth (per-frame PNGs + JSON, beams.csv, laser.csv, targets.csv, trajectory.csv, run.json).
#pragma once

#include <iosfwd>
#include <string>

#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct RenderJobOptions {
  int frames = 30;
  std::string out_dir;
  bool progress = false;  // progress line on stderr (only when it is a terminal)
};

// Throws InputError for bad input before anything is written.
void RunRenderJob(const bench::TubeBenchConfig& config, const RenderJobOptions& options,
                  std::ostream& log);

}  // namespace silbench::experiments
