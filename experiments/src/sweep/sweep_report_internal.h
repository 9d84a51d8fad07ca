// The parts of the sweep report (sweep/sweep_report.h) that its files share: the finished
// cells as read from their cell.json (sweep_report.cc, which also writes the page), the tables
// (sweep_tables.cc), the T(d, v) regression (sweep_regression.cc) and the plots
// (sweep_plots.cc). Private to the report.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "error_budget.h"
#include "silbench/experiments/report/regression.h"
#include "silbench/experiments/sweep/experiment.h"

namespace silbench::experiments {

constexpr const char* kDiameterKey = "targets.tube.diameter";
constexpr const char* kSpeedKey = "belt.speed";

struct CellData {
  const ExperimentCell* cell = nullptr;
  nlohmann::ordered_json j;
  double d_m = 0.0, v_mps = 0.0;
  const ReferenceRow* paper = nullptr;
};

// sweep_report.cc

std::string F(const char* fmt, double v);  // one number, printf's format
std::string Html(const std::string& s);    // escaped for HTML text and attributes

// The cell's value of grid key `key` ("" when it has none).
std::string ParamValue(const ExperimentCell& c, const std::string& key);

// "kind = onnx, ..." (or "onnx, ..." without the keys): the cell's values of the grid keys not
// in `shown` (keys by their last part), in grid order; "" when there are none.
std::string OtherKeysLabel(const Experiment& e, const ExperimentCell& c,
                           const std::vector<std::string>& shown, bool with_keys = true);

// sweep_tables.cc

// results.csv: one row per cell.
std::string ResultsCsv(const Experiment& e, const std::vector<CellData>& cells);
// One row of the report's table of T(d, v) fits, from a fit of regression.json.
std::string FitRow(const std::string& name, const nlohmann::ordered_json& fit,
                   const std::string& what);
// The results table, one row per cell, the paper's values beside them.
std::string ResultsTableHtml(const Experiment& e, const std::vector<CellData>& cells);
// The cells as the error budget (error_budget.h) reads them.
std::vector<BudgetCell> BudgetCells(const std::vector<CellData>& cells);

// sweep_regression.cc

// The T(d, v) fit inputs: one sample per cell (its mean T), per measured target, per row of
// the paper's table.
struct DelaySamples {
  std::vector<DelaySample> per_cell, per_target, paper;
};

// The samples of the cells of `group` (all cells when null).
DelaySamples Samples(const Experiment& e, const std::vector<CellData>& cells,
                     const std::string* group = nullptr);

// regression.json: per cell (as the paper: one mean T per cell), per target, the paper's.
nlohmann::ordered_json Regression(const Experiment& e, const std::vector<CellData>& cells,
                                  const DelaySamples& d, QuadraticFit* cell_fit, bool* cell_fitted);

// sweep_plots.cc

using PlotList = std::vector<std::pair<std::string, std::string>>;  // file, caption

// plots/*.png: Ptrig, Err and T per cell against the swept key, the fitted T(d, v) when there is
// one, and the oscilloscope trace of the middle cell; returns them with their captions.
PlotList WritePlots(const Experiment& e, const std::vector<CellData>& cells,
                    const std::filesystem::path& out, const QuadraticFit& cell_fit,
                    bool cell_fitted, const std::vector<DelaySample>& per_cell);

}  // namespace silbench::experiments
