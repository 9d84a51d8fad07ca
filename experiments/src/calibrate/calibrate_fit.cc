// The fits of silbench calibrate: the objective, NLopt's DIRECT-L and Sbplx in coordinates
// scaled to the unit box, refits for the bootstrap and the leave-one-cell-out table.
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include "calibrate/calibrate_internal.h"

namespace silbench::experiments {
namespace {

constexpr double kErrTolerance = 0.30;   // relative
constexpr double kPtrigTolerance = 5.0;  // points

struct FitState {
  Evaluator* ev = nullptr;
  const std::vector<FitKey>* keys = nullptr;
  const std::vector<MatchedCell>* cells = nullptr;
  const std::vector<double>* weights = nullptr;
  FitResult best;
  int evals = 0;
  const FitProgress* progress = nullptr;
  std::exception_ptr error;
};

std::vector<double> ToValues(const std::vector<FitKey>& keys, const double* u) {
  std::vector<double> x(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double t = std::clamp(u[i], 0.0, 1.0);
    x[i] = keys[i].lo + t * (keys[i].hi - keys[i].lo);
  }
  return x;
}

double Evaluate(unsigned n, const double* u, double* /*grad*/, void* data) {
  auto* s = static_cast<FitState*>(data);
  try {
    (void)n;
    const std::vector<double> x = ToValues(*s->keys, u);
    const double f = Objective(*s->cells, s->ev->Evaluate(x), *s->weights);
    ++s->evals;
    if (s->best.x.empty() || f < s->best.objective) {
      s->best.x = x;
      s->best.objective = f;
    }
    if (s->progress && *s->progress) (*s->progress)(s->evals, s->best.objective);
    return f;
  } catch (...) {
    s->error = std::current_exception();
    return std::numeric_limits<double>::infinity();
  }
}

// Runs one NLopt algorithm from `start` (unit coordinates) for up to `evals` evaluations, with
// initial steps of `step`. No tolerance on the objective: Err moves in steps of a frame's travel,
// and a stop on the first flat stretch would end the search on a plateau.
void RunNlopt(nlopt_algorithm algorithm, FitState* s, std::vector<double> start, int evals,
              double step = 0.05) {
  if (evals <= 0) return;
  const unsigned n = static_cast<unsigned>(start.size());
  nlopt_opt opt = nlopt_create(algorithm, n);
  if (!opt) throw std::runtime_error("NLopt could not create its optimiser");
  const std::vector<double> lo(n, 0.0), hi(n, 1.0), steps(n, step);
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, Evaluate, s);
  nlopt_set_maxeval(opt, evals);
  nlopt_set_xtol_abs1(opt, 1e-4);
  nlopt_set_initial_step(opt, steps.data());
  double f = 0.0;
  (void)nlopt_optimize(opt, start.data(), &f);
  nlopt_destroy(opt);
  if (s->error) std::rethrow_exception(s->error);
}

std::vector<double> ToUnit(const std::vector<FitKey>& keys, const std::vector<double>& x) {
  std::vector<double> u(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    u[i] = std::clamp((x[i] - keys[i].lo) / (keys[i].hi - keys[i].lo), 0.0, 1.0);
  }
  return u;
}

// Subplex from the best point, restarted with halving steps while it improves or the steps are
// coarse, until `evals` evaluations are spent.
void LocalSearch(FitState* s, const std::vector<FitKey>& keys, int evals) {
  const int end = s->evals + evals;
  for (double step = 0.1; step >= 0.005 && s->evals < end;) {
    const double before = s->best.objective;
    RunNlopt(NLOPT_LN_SBPLX, s, ToUnit(keys, s->best.x), end - s->evals, step);
    if (!(s->best.objective < before)) step *= 0.5;
  }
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
  double sum = 0.0, wsum = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (weights[i] <= 0.0) continue;
    const ReferenceRow& ref = cells[i].ref;
    const CellScore& s = scores[i];
    // A cell with no measured target has no Err: as bad as missing the reference by 100 %.
    const double err_cm = s.measured > 0 ? 100.0 * s.err_m : 0.0;
    const double e = (err_cm - ref.err_cm) / (kErrTolerance * std::max(ref.err_cm, 0.05));
    const double p = (100.0 * s.ptrig - ref.ptrig_pct) / kPtrigTolerance;
    sum += weights[i] * (e * e + p * p);
    wsum += weights[i];
  }
  return wsum > 0.0 ? sum / wsum : 0.0;
}

FitResult FitGlobal(Evaluator& ev, const std::vector<FitKey>& keys,
                    const std::vector<MatchedCell>& cells, const std::vector<double>& weights,
                    int max_evals, const FitProgress& progress) {
  FitState s{&ev, &keys, &cells, &weights, {}, 0, &progress, nullptr};
  const int global = max_evals / 2;
  RunNlopt(NLOPT_GN_DIRECT_L, &s, std::vector<double>(keys.size(), 0.5), global);
  LocalSearch(&s, keys, max_evals - s.evals);
  s.best.evaluations = s.evals;
  return s.best;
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
  const FitProgress none;
  FitState s{&ev, &keys, &cells, &weights, {}, 0, &none, nullptr};
  // The start point first: a refit can only improve on it.
  s.best.x = start;
  s.best.objective = Objective(cells, ev.Evaluate(start), weights);
  LocalSearch(&s, keys, max_evals);
  s.best.evaluations = s.evals;
  return s.best;
}

}  // namespace silbench::experiments
