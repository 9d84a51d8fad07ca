// Statistics the metrics and the perception methods share: sample summaries, the normal
// distribution's quantile function and the Shapiro-Wilk test of normality.
#pragma once

#include <vector>

namespace silbench {

// Mean, largest value and standard deviation of v (population: over n; sample: over n - 1,
// 0 for fewer than two values); 0 for no values.
double Mean(const std::vector<double>& v);
double Max(const std::vector<double>& v);
double Std(const std::vector<double>& v);
double SampleStd(const std::vector<double>& v);

// The q-quantile of v (0 <= q <= 1), linear between order statistics (numpy's default); 0 for
// no values.
double Quantile(std::vector<double> v, double q);

// The standard normal distribution's cumulative distribution and its inverse (0 < p < 1;
// Acklam's rational approximation refined by one Halley step, about 1e-15 relative).
double NormalCdf(double z);
double NormalQuantile(double p);

struct ShapiroWilk {
  int n = 0;
  double w = 1.0;      // the statistic, 0 < W <= 1 (1: the sample lies on a normal's quantiles)
  double p = 1.0;      // the p-value of H0 "drawn from a normal distribution"
  bool valid = false;  // 3 <= n <= 5000 and the values are not all equal
};

// The Shapiro-Wilk test with Royston's (1995, AS R94) coefficients and p-value approximation,
// as R's shapiro.test and scipy.stats.shapiro compute it.
ShapiroWilk ShapiroWilkTest(std::vector<double> x);

}  // namespace silbench
