// The box search of silbench calibrate on a bench-shaped problem with a known answer: Err that
// the box terms move along a thin valley, Ptrig that the confidence terms move in steps and
// across a plateau where every target is lost.
#include "silbench/experiments/calibrate/box_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using silbench::experiments::FitSearch;
using silbench::experiments::RefineInBox;
using silbench::experiments::SearchBox;
using silbench::experiments::SearchKey;
using silbench::experiments::SearchValue;

// Table 5's cells: a tube's width in pixels (4, 7, 10 cm at 0.9 m) and its blur (0.3, 0.5, 0.7
// m/s in a 12 ms exposure).
constexpr double kWidth[3] = {19.0, 33.0, 47.0};
constexpr double kBlur[3] = {1.7, 2.9, 4.1};

struct Cell {
  double err_cm, ptrig_pct;
};

// x: bias_x, bias_px, blur_bias_x (box terms), score, score_per_blur_px, miss. Err in steps of
// 0.02 cm and Ptrig in steps of 2 points (50 targets a cell), as the bench's are.
Cell Bench(const std::vector<double>& x, int d, int v) {
  const double edge_px = kWidth[d] * (x[0] + x[2] * kBlur[v]) + x[1];
  const double err = 0.02 * std::round((0.15 + 0.11 * std::abs(edge_px)) / 0.02);
  const double own = 0.9;  // the detector's own confidence (score 0 keeps it)
  const double confidence = (x[3] > 0.0 ? x[3] : own) - x[4] * kBlur[v];
  const double tracked = std::clamp((confidence - 0.5) / 0.15, 0.0, 1.0);
  return {err, 2.0 * std::round(50.0 * (1.0 - x[5]) * tracked)};
}

SearchValue Objective(const std::vector<double>& x, const std::vector<double>& truth) {
  SearchValue out;
  for (int d = 0; d < 3; ++d) {
    for (int v = 0; v < 3; ++v) {
      const Cell got = Bench(x, d, v), ref = Bench(truth, d, v);
      const double e = (got.err_cm - ref.err_cm) / (0.3 * ref.err_cm);
      const double p = (got.ptrig_pct - ref.ptrig_pct) / 5.0;
      out.total += (e * e + p * p) / 9.0;
      out.stage0.push_back(e / 3.0);
      out.all.push_back(e / 3.0);
      out.all.push_back(p / 3.0);
    }
  }
  return out;
}

const std::vector<SearchKey> kKeys = {{-0.5, 1.0, 0}, {-30.0, 30.0, 0}, {-0.2, 0.2, 0},
                                      {0.0, 1.0, 1},  {0.0, 1.0, 1},    {0.0, 1.0, 1}};
const std::vector<double> kTruth = {0.77, -4.7, -0.105, 0.8, 0.05, 0.06};
const std::vector<double> kNeutral = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // the uncalibrated bench

TEST(BoxSearchTest, StagedSearchFindsTheValleyAndCrossesThePlateau) {
  int evaluations = 0;
  const auto f = [&](const std::vector<double>& x) {
    ++evaluations;
    return Objective(x, kTruth);
  };
  const double uncalibrated = f(kNeutral).total;
  ASSERT_GT(uncalibrated, 10.0);
  const auto r = SearchBox(kKeys, f, kNeutral, 600, FitSearch::kStaged);
  EXPECT_LE(r.evaluations, 600);
  EXPECT_LT(r.objective, 0.05) << "uncalibrated " << uncalibrated;
  // Every cell within the tolerances the project holds a calibration to.
  for (int d = 0; d < 3; ++d) {
    for (int v = 0; v < 3; ++v) {
      const Cell got = Bench(r.x, d, v), ref = Bench(kTruth, d, v);
      EXPECT_LE(std::abs(got.err_cm - ref.err_cm), 0.3 * ref.err_cm) << d << " " << v;
      EXPECT_LE(std::abs(got.ptrig_pct - ref.ptrig_pct), 5.0) << d << " " << v;
    }
  }
  // A local search alone from the same start, with the same budget, stays far from it: the
  // global stages are what find the basin.
  const auto local = RefineInBox(kKeys, f, kNeutral, 600);
  EXPECT_GT(local.objective, 10.0 * std::max(r.objective, 0.01));
}

TEST(BoxSearchTest, TheSameObjectiveGivesTheSamePointsInTheSameOrder) {
  std::vector<std::vector<double>> a, b;
  const auto record = [](std::vector<std::vector<double>>* seen) {
    return [seen](const std::vector<double>& x) {
      seen->push_back(x);
      return Objective(x, kTruth);
    };
  };
  const auto ra = SearchBox(kKeys, record(&a), kNeutral, 200, FitSearch::kStaged);
  const auto rb = SearchBox(kKeys, record(&b), kNeutral, 200, FitSearch::kStaged);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.x, rb.x);
  EXPECT_LE(a.size(), 200u);
}

TEST(BoxSearchTest, ARefitIsNeverWorseThanItsStart) {
  const auto f = [](const std::vector<double>& x) { return Objective(x, kTruth); };
  const std::vector<double> near = {0.7, -4.0, -0.1, 0.85, 0.06, 0.05};
  const auto r = RefineInBox(kKeys, f, near, 60);
  EXPECT_LE(r.objective, f(near).total);
  EXPECT_LE(r.evaluations, 60);
}

}  // namespace
