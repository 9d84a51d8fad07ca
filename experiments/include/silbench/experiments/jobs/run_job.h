// `silbench run`: one closed-loop bench run (calibration passes, then the measured targets),
// written as summary.json, targets.csv, trace.csv (the oscilloscope), tracks.csv,
// detections.csv, events.csv, trace.png (Fig. 11 style) and, with --video, an annotated PNG
// sequence under video/.
#pragma once

#include <iosfwd>
#include <string>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct RunJobOptions {
  std::string out_dir;
  bool video = false;
  bool progress = false;
  double trace_rate_hz = 1000.0;  // oscilloscope sample rate
};

// Throws InputError for bad input before anything is written.
// IncompleteRun when an external stack faults mid-run (its partial CSVs are then kept in
// "<out_dir>.incomplete").
bench::BenchRunResult RunBenchJob(const bench::TubeBenchConfig& config,
                                  const RunJobOptions& options, std::ostream& log);

}  // namespace silbench::experiments
