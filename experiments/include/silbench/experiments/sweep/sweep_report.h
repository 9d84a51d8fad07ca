// The report of a finished sweep (sweep.h), built from its cell folders alone, so that a resumed
// sweep and an uninterrupted one give the same bytes.
#pragma once

#include <string>

#include "silbench/experiments/sweep/experiment.h"

namespace silbench::experiments {

// Builds results.csv, regression.json, plots/, report.html and MANIFEST.sha256 in `out_dir` from
// the finished cells. Throws std::runtime_error when a cell is missing or unreadable.
void WriteSweepReport(const Experiment& experiment, const std::string& out_dir, bool quick);

}  // namespace silbench::experiments
