// core/statistics.h: the sample summaries every report uses, the normal distribution's quantile
// function, and the Shapiro-Wilk test against scipy.stats.shapiro on fixed samples (scipy 1.10
// computes in single precision: its W and p agree with ours to about 1e-6).
#include "silbench/core/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace silbench {
namespace {

TEST(StatisticsTest, QuantilesAreLinearBetweenOrderStatistics) {
  EXPECT_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_EQ(Quantile({3.0}, 0.9), 3.0);
  EXPECT_DOUBLE_EQ(Quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);  // numpy: 2.5
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.1);
  EXPECT_DOUBLE_EQ(Quantile({1.0, 2.0}, 1.0), 2.0);
}

TEST(StatisticsTest, MeanMaxAndBothStandardDeviations) {
  const std::vector<double> v = {2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0};
  EXPECT_DOUBLE_EQ(Mean(v), 5.0);
  EXPECT_DOUBLE_EQ(Max(v), 9.0);
  EXPECT_DOUBLE_EQ(Std(v), 2.0);                        // population: over n
  EXPECT_DOUBLE_EQ(SampleStd(v), std::sqrt(32.0 / 7));  // sample: over n - 1
  EXPECT_EQ(Mean({}), 0.0);
  EXPECT_EQ(Max({}), 0.0);
  EXPECT_EQ(Std({}), 0.0);
  EXPECT_EQ(SampleStd({3.0}), 0.0);
}

TEST(StatisticsTest, NormalQuantileInvertsTheCdf) {
  for (const double p : {1e-10, 0.001, 0.02425, 0.1, 0.5, 0.77, 0.975, 0.999999})
    EXPECT_NEAR(NormalCdf(NormalQuantile(p)), p, 1e-12 * std::max(1.0, p / 1e-3)) << p;
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-12);
}

TEST(StatisticsTest, ShapiroWilkMatchesScipyOnKnownSamples) {
  std::vector<double> twenty(20), skewed(30);
  std::iota(twenty.begin(), twenty.end(), 1.0);
  for (int i = 0; i < 30; ++i) skewed[static_cast<std::size_t>(i)] = std::exp(0.25 * i);
  const std::vector<double> normal50 = {
      14.0818, 4.8887,  10.8362, 8.8645,  9.0947,  9.5688,  5.96,    9.5361,  8.2696,  16.646,
      10.4516, 9.2947,  9.4374,  8.6639,  7.8897,  9.2184,  10.9639, 9.5229,  11.9155, 9.6004,
      10.0485, 13.0916, 11.0902, 8.9895,  9.6343,  11.0811, 13.8702, 9.4608,  9.5129,  12.0046,
      8.2271,  9.4166,  11.7651, 11.1607, 10.183,  11.3402, 4.3437,  12.0426, 8.0807,  6.6628,
      10.5529, 11.4011, 9.1105,  7.8472,  10.0522, 9.8945,  12.8112, 11.4948, 10.3876, 12.2233};
  struct Case {
    std::vector<double> x;
    double w, p;  // scipy.stats.shapiro
  };
  const Case cases[] = {
      {{1.0, 2.0, 4.0}, 0.9642857313156128, 0.6368856430053711},
      {{2.1, 3.4, 1.9, 5.6, 4.2}, 0.9346879124641418, 0.6286678910255432},
      {{148, 154, 158, 160, 161, 162, 166, 170, 182, 195}, 0.9080491662025452, 0.2678582966327667},
      {twenty, 0.9603754281997681, 0.55137699842453},
      {skewed, 0.654542088508606, 3.626533384704089e-07},
      {normal50, 0.9684142470359802, 0.19935342669487}};
  for (const Case& c : cases) {
    const ShapiroWilk r = ShapiroWilkTest(c.x);
    ASSERT_TRUE(r.valid) << c.x.size();
    EXPECT_NEAR(r.w, c.w, 2e-6) << c.x.size();
    EXPECT_NEAR(r.p, c.p, 5e-6 * std::max(1.0, c.p * 10.0)) << c.x.size();
  }
  EXPECT_FALSE(ShapiroWilkTest({1.0, 2.0}).valid);       // too few
  EXPECT_FALSE(ShapiroWilkTest({3.0, 3.0, 3.0}).valid);  // all equal
}

}  // namespace
}  // namespace silbench
