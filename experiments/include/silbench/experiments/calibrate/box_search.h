// The minimiser behind silbench calibrate's fits, apart from the bench: a box of keys, an
// objective that also reports the part of it the box terms move, and a budget of evaluations.
// Deterministic: the same objective gives the same points in the same order.
#pragma once

#include <functional>
#include <vector>

#include "silbench/experiments/calibrate/calibrate.h"

namespace silbench::experiments {

// A key's range and its stage in the staged search: 0 a term that moves where the boxes' edges
// are (Err), 1 one that moves whether a target is tracked at all (Ptrig), 2 any other.
struct SearchKey {
  double lo = 0.0, hi = 1.0;
  int stage = 2;
};

// An objective value: the total the search minimises, and the residuals whose sum of squares is
// the part of it that the stage-0 keys are fitted to first (for Table 5: each cell's Err miss in
// units of its tolerance, weighted).
struct SearchValue {
  double total = 0.0;
  std::vector<double> stage0;
  std::vector<double> all;  // residuals whose sum of squares is the total (empty: none)
};

using SearchObjective = std::function<SearchValue(const std::vector<double>& x)>;
using SearchProgress = std::function<void(int evaluations, double best)>;

struct SearchResult {
  std::vector<double> x;
  double objective = 0.0;
  int evaluations = 0;
};

// The stage of a fitted scene key: the detector error model's box terms (bias*, blur_bias_x,
// noise_*) 0, its confidence, miss and false-positive terms 1, any other key 2.
int SearchStageOf(const std::string& key);

// Minimises f.total over the box from `start` in at most `max_evals` evaluations.
// FitSearch::kStaged: (1) where there are stage-0 keys, in a sixth of the budget (at least 40
// evaluations per key, at most a third), the stage-0 keys alone on the sum of squares of f.stage0,
// the others held at the start: DIRECT-L over their box for a third of it (|Err| can be met with
// boxes too wide or too narrow), then Levenberg-Marquardt with forward-difference Jacobians (the
// box terms move Err nearly linearly, along a valley too thin for a search that ignores the
// residuals: blur_bias_x's basin is 1/80 of its range) from the start, from DIRECT-L's best and
// from 4 points with the first two keys at the corners of their range's centre half, then Subplex;
// (2) where there are other keys, until half the budget, they alone on f.total, the stage-0 ones
// held: each scanned over its whole range (9 values, then 4 around the best), then DIRECT-L over
// their box, then Subplex; (3) every key: Subplex from the three best distinct points so far, then
// from the best, until the budget. FitSearch::kDirect (the search before issue 35): DIRECT-L over
// the whole box for half the budget, then Subplex from its best point.
SearchResult SearchBox(const std::vector<SearchKey>& keys, const SearchObjective& f,
                       const std::vector<double>& start, int max_evals, FitSearch search,
                       const SearchProgress& progress = {});

// Subplex from `start` (restarted with halving steps) for at most `max_evals` evaluations; the
// start is evaluated first, so the result is never worse than it.
SearchResult RefineInBox(const std::vector<SearchKey>& keys, const SearchObjective& f,
                         const std::vector<double>& start, int max_evals);

}  // namespace silbench::experiments
