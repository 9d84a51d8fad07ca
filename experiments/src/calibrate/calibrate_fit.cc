// The fits of silbench calibrate: the objective, the main fit and the refits for the bootstrap
// and the leave-one-cell-out table, on the box search of box_search.h.
#include <algorithm>
#include <cmath>

#include "calibrate/calibrate_internal.h"
#include "silbench/experiments/calibrate/box_search.h"

namespace silbench::experiments {
namespace {

constexpr double kErrTolerance = 0.30;   // relative
constexpr double kPtrigTolerance = 5.0;  // points

// The objective and the Err terms' residuals (each cell's miss in tolerances, weighted so that
// their sum of squares is the Err terms' share of the objective).
SearchValue ObjectiveParts(const std::vector<MatchedCell>& cells,
                           const std::vector<CellScore>& scores,
                           const std::vector<double>& weights) {
  double wsum = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) wsum += std::max(weights[i], 0.0);
  SearchValue v;
  if (!(wsum > 0.0)) return v;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (weights[i] <= 0.0) continue;
    const ReferenceRow& ref = cells[i].ref;
    const CellScore& s = scores[i];
    // A cell with no measured target has no Err: as bad as missing the reference by 100 %.
    const double err_cm = s.measured > 0 ? 100.0 * s.err_m : 0.0;
    const double e = (err_cm - ref.err_cm) / (kErrTolerance * std::max(ref.err_cm, 0.05));
    const double p = (100.0 * s.ptrig - ref.ptrig_pct) / kPtrigTolerance;
    v.total += weights[i] * (e * e + p * p) / wsum;
    v.stage0.push_back(std::sqrt(weights[i] / wsum) * e);
    v.all.push_back(std::sqrt(weights[i] / wsum) * e);
    v.all.push_back(std::sqrt(weights[i] / wsum) * p);
  }
  return v;
}

std::vector<SearchKey> SearchKeys(const std::vector<FitKey>& keys) {
  std::vector<SearchKey> out;
  for (const FitKey& k : keys) out.push_back({k.lo, k.hi, SearchStageOf(k.key)});
  return out;
}

SearchObjective ObjectiveOf(Evaluator& ev, const std::vector<MatchedCell>& cells,
                            const std::vector<double>& weights) {
  return [&ev, &cells, &weights](const std::vector<double>& x) {
    return ObjectiveParts(cells, ev.Evaluate(x), weights);
  };
}

}  // namespace

const std::vector<CellScore>& Evaluator::Evaluate(const std::vector<double>& x) {
  const auto it = index_.find(x);
  if (it != index_.end()) return history_[it->second].scores;
  history_.push_back({x, Compute(x)});
  index_[x] = history_.size() - 1;
  return history_.back().scores;
}

double Objective(const std::vector<MatchedCell>& cells, const std::vector<CellScore>& scores,
                 const std::vector<double>& weights) {
  return ObjectiveParts(cells, scores, weights).total;
}

FitResult FitGlobal(Evaluator& ev, const std::vector<FitKey>& keys,
                    const std::vector<MatchedCell>& cells, const std::vector<double>& weights,
                    int max_evals, const FitProgress& progress, const std::vector<double>& start,
                    FitSearch search) {
  const SearchResult r = SearchBox(SearchKeys(keys), ObjectiveOf(ev, cells, weights), start,
                                   max_evals, search, progress);
  return {r.x, r.objective, r.evaluations};
}

FitResult Refit(Evaluator& ev, const std::vector<FitKey>& keys,
                const std::vector<MatchedCell>& cells, const std::vector<double>& weights,
                const std::vector<double>& start, int max_evals, bool from_history) {
  if (from_history) {
    FitResult best;
    for (const Evaluator::Point& p : ev.history()) {
      const double f = Objective(cells, p.scores, weights);
      if (best.x.empty() || f < best.objective) best = {p.x, f, 0};
    }
    return best;
  }
  const SearchResult r =
      RefineInBox(SearchKeys(keys), ObjectiveOf(ev, cells, weights), start, max_evals);
  return {r.x, r.objective, r.evaluations};
}

}  // namespace silbench::experiments
