// The fruit-track job's tables (private to the job, jobs/fruit_track_job.cc): the paper's Table 3
// (IDF1 and MOTA against the score threshold) and Table 4 (ByteTrack by ripeness) as Markdown, and
// the thresholds' and sequences' CSVs (thresholds.csv, sequences.csv). Percent in the tables.
#pragma once

#include <string>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/experiments/jobs/fruit_track_job.h"

namespace silbench::experiments::fruit_track_tables {

// part / whole, 0 for an empty whole (MT and ML shares).
double Fraction(int part, int whole);

std::string Table3(const FruitTrackResult& r);
std::string Table4(const bench::LitchiBenchConfig& config, const FruitTrackResult& r);
std::string ThresholdCsv(const FruitTrackResult& r);
std::string SequenceCsv(const FruitTrackResult& r);

}  // namespace silbench::experiments::fruit_track_tables
