// The error budget of a sweep with `variants:` (sweep/experiment.h): per variant (one error
// source switched off, say) the mean Err, T and Ptrig over its cells and their change against the
// first variant (the reference, every source on), with each (d, v) cell's Err beside them.
// Private to the report.
#pragma once

#include <string>
#include <vector>

#include "silbench/experiments/sweep/experiment.h"

namespace silbench::experiments {

struct BudgetCell {
  std::string variant;
  double d_m = 0.0, v_mps = 0.0;
  double ptrig = 0.0, err_mean_m = 0.0, t_mean_s = 0.0;
};

// error_budget.csv: variant, overrides, cells, ptrig_mean, err_mean_m, t_mean_s and the changes
// against the reference (d_ptrig, d_err_m, d_t_s), then err_m_d<D>_v<V> per (d, v) cell.
std::string ErrorBudgetCsv(const Experiment& e, const std::vector<BudgetCell>& cells);
// The same as an HTML section.
std::string ErrorBudgetHtml(const Experiment& e, const std::vector<BudgetCell>& cells);
// With a reference table: each (d, v) cell as one row, the reference's Ptrig and Err beside every
// variant's (for calibrated vs physics-only: what calibration adds, per cell), each value marked
// where it is within the tolerances a calibration is held to (Err within 30 %, Ptrig within 5
// points), and the count of such cells per variant. Empty without a reference.
std::string VariantsByCellHtml(const Experiment& e, const std::vector<BudgetCell>& cells);

}  // namespace silbench::experiments
