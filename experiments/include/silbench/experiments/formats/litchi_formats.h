// The files of the litchi jobs: the picking job's clusters.csv and summary.json, the fruit
// localisation's fruits.csv and its summary.json section (`silbench picking`, `preposition`).
#pragma once

#include <string>
#include <vector>

#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/perception/stereo/stereo_calibration.h"

namespace silbench::experiments {

// clusters.csv: one row per cluster and method.
std::string PickingCsv(const std::vector<bench::PickingRecord>& rows);

// fruits.csv, and summary.json's fruit_localisation (its metrics, and by the true distance from
// the RGB-D camera in 0.5 m bins) as JSON text.
std::string FruitCsv(const std::vector<bench::FruitRecord>& rows);
std::string FruitLocalisationJson(const bench::FruitLocalisation& fruits);

// summary.json's text for the records.
std::string PickingSummaryJson(const bench::LitchiBenchConfig& config,
                               const std::vector<bench::PickingRecord>& records,
                               const perception::StereoCalibration* calibration = nullptr,
                               const bench::FruitLocalisation* fruits = nullptr);

}  // namespace silbench::experiments
