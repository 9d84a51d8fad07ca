// The empirical delay model of paper 004 §3.3: a quadratic regression of T over (d, v),
//   T = b0 + b1 d + b2 v + b3 d v + b4 d^2 + b5 v^2,
// fitted by least squares (QR, column-pivoted), with its R^2 and the Pearson correlation
// coefficients of d with T and of v with T.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace silbench::experiments {

struct DelaySample {
  double d = 0.0;  // m (or any unit, used consistently)
  double v = 0.0;  // m/s
  double t = 0.0;  // s
};

struct QuadraticFit {
  // false: the samples cannot be fitted, `reason` says why (b, r2, ... are then 0).
  bool fitted = false;
  std::string reason;
  std::array<double, 6> b{};  // b0 .. b5 as above
  double r2 = 0.0;
  double pearson_d = 0.0;  // correlation of d with T
  double pearson_v = 0.0;  // correlation of v with T
  int samples = 0;

  double Predict(double d, double v) const {
    return b[0] + b[1] * d + b[2] * v + b[3] * d * v + b[4] * d * d + b[5] * v * v;
  }
};

// Not fitted (a fit that may legitimately fail says so in its value) when there are fewer than
// 6 samples or the design is singular (fewer than three distinct values of d or of v).
QuadraticFit FitQuadraticDelay(const std::vector<DelaySample>& samples);

// Pearson correlation coefficient; 0 when either series is constant.
double Pearson(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace silbench::experiments
