// The T(d, v) delay model of paper 004 §3.3: exact recovery of known coefficients, R^2 and the
// Pearson coefficients, and clear errors for designs that cannot be fitted.
#include "silbench/experiments/report/regression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace silbench::experiments {
namespace {

TEST(RegressionTest, RecoversKnownCoefficientsExactly) {
  const std::array<double, 6> b = {0.21, -1.3, -0.42, 0.9, 4.1, 0.17};
  std::vector<DelaySample> samples;
  for (double d : {0.04, 0.07, 0.10})
    for (double v : {0.3, 0.5, 0.7}) {
      const double t = b[0] + b[1] * d + b[2] * v + b[3] * d * v + b[4] * d * d + b[5] * v * v;
      samples.push_back({d, v, t});
    }
  const QuadraticFit fit = FitQuadraticDelay(samples);
  ASSERT_TRUE(fit.fitted);
  EXPECT_TRUE(fit.reason.empty());
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(fit.b[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)], 1e-9)
        << "b" << k;
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
  EXPECT_EQ(fit.samples, 9);
  EXPECT_NEAR(fit.Predict(0.05, 0.4),
              b[0] + b[1] * 0.05 + b[2] * 0.4 + b[3] * 0.02 + b[4] * 0.0025 + b[5] * 0.16, 1e-12);
}

TEST(RegressionTest, NoisyDataGiveRSquaredBelowOne) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<DelaySample> samples;
  for (double d : {0.04, 0.07, 0.10})
    for (double v : {0.3, 0.5, 0.7})
      for (int k = 0; k < 5; ++k) samples.push_back({d, v, 0.02 + 1.2 * d - 0.1 * v + noise(rng)});
  const QuadraticFit fit = FitQuadraticDelay(samples);
  EXPECT_GT(fit.r2, 0.8);
  EXPECT_LT(fit.r2, 1.0);
  EXPECT_GT(fit.pearson_d, 0.5);   // T grows with d
  EXPECT_LT(fit.pearson_v, -0.2);  // and falls with v
}

TEST(RegressionTest, PearsonMatchesHandValues) {
  EXPECT_NEAR(Pearson({1, 2, 3}, {2, 4, 6}), 1.0, 1e-15);
  EXPECT_NEAR(Pearson({1, 2, 3}, {3, 2, 1}), -1.0, 1e-15);
  EXPECT_NEAR(Pearson({1, 2, 3, 4}, {1, 3, 2, 4}), 0.8, 1e-12);
  EXPECT_EQ(Pearson({1, 1, 1}, {1, 2, 3}), 0.0);
}

TEST(RegressionTest, RejectsDesignsThatCannotBeFitted) {
  const QuadraticFit one = FitQuadraticDelay({{0.04, 0.3, 0.1}});
  EXPECT_FALSE(one.fitted);
  EXPECT_EQ(one.reason, "the quadratic delay model needs at least 6 samples");
  std::vector<DelaySample> two_speeds;
  for (double d : {0.04, 0.07, 0.10})
    for (double v : {0.3, 0.5}) two_speeds.push_back({d, v, d + v});
  const QuadraticFit singular = FitQuadraticDelay(two_speeds);
  EXPECT_FALSE(singular.fitted);
  EXPECT_EQ(singular.reason,
            "the quadratic delay model needs three or more distinct d and v values");
  EXPECT_EQ(singular.r2, 0.0);
}

}  // namespace
}  // namespace silbench::experiments

namespace silbench::experiments {
namespace {

// Table 5 of paper 004 (d in m, v in m/s, T in s): the paper reports R^2 = 0.996 for its
// quadratic model and Pearson coefficients 0.563 (d, T) and -0.758 (v, T).
TEST(RegressionTest, ReproducesThePapersTableFiveStatistics) {
  const std::vector<DelaySample> table5 = {
      {0.04, 0.3, 0.047}, {0.04, 0.5, 0.024}, {0.04, 0.7, 0.008},
      {0.07, 0.3, 0.108}, {0.07, 0.5, 0.056}, {0.07, 0.7, 0.028},
      {0.10, 0.3, 0.141}, {0.10, 0.5, 0.072}, {0.10, 0.7, 0.034}};
  const QuadraticFit fit = FitQuadraticDelay(table5);
  EXPECT_NEAR(fit.r2, 0.996, 0.002);
  EXPECT_NEAR(fit.pearson_d, 0.563, 0.005);
  EXPECT_NEAR(fit.pearson_v, -0.758, 0.005);
}

}  // namespace
}  // namespace silbench::experiments
