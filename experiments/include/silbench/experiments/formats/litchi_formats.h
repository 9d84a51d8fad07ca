// The files of the litchi jobs: the picking job's clusters.csv and summary.json, the fruit
// localisation's fruits.csv and its summary.json section (`silbench picking`, `preposition`).
#pragma once

#include <string>
#include <vector>

#include "silbench/experiments/loop/litchi_scoring.h"
#include "silbench/experiments/scene/litchi_bench_config.h"
#include "silbench/perception/stereo/stereo_calibration.h"

namespace silbench::experiments {

// clusters.csv: one row per cluster and method.
std::string PickingCsv(const std::vector<PickingRecord>& rows);

// fruits.csv, and summary.json's fruit_localisation (its metrics, and by the true distance from
// the RGB-D camera in 0.5 m bins) as JSON text.
std::string FruitCsv(const std::vector<FruitRecord>& rows);
std::string FruitLocalisationJson(const FruitLocalisation& fruits);

// summary.json's text for the records.
std::string PickingSummaryJson(const LitchiBenchConfig& config,
                               const std::vector<PickingRecord>& records,
                               const perception::StereoCalibration* calibration = nullptr,
                               const FruitLocalisation* fruits = nullptr);

}  // namespace silbench::experiments
