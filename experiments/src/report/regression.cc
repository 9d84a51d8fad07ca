#include "silbench/experiments/report/regression.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace silbench::experiments {

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.empty())
    throw std::invalid_argument("Pearson: series differ in size");
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx <= 0.0 || syy <= 0.0) return 0.0;
  return sxy / std::sqrt(sxx * syy);
}

QuadraticFit FitQuadraticDelay(const std::vector<DelaySample>& samples) {
  const auto n = static_cast<Eigen::Index>(samples.size());
  QuadraticFit fit;
  if (n < 6) {
    fit.reason = "the quadratic delay model needs at least 6 samples";
    return fit;
  }
  Eigen::MatrixXd A(n, 6);
  Eigen::VectorXd t(n);
  std::vector<double> ds, vs, ts;
  for (Eigen::Index i = 0; i < n; ++i) {
    const DelaySample& s = samples[static_cast<std::size_t>(i)];
    A.row(i) << 1.0, s.d, s.v, s.d * s.v, s.d * s.d, s.v * s.v;
    t[i] = s.t;
    ds.push_back(s.d);
    vs.push_back(s.v);
    ts.push_back(s.t);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 6) {
    fit.reason = "the quadratic delay model needs three or more distinct d and v values";
    return fit;
  }
  const Eigen::VectorXd b = qr.solve(t);
  fit.fitted = true;
  for (int k = 0; k < 6; ++k) fit.b[static_cast<std::size_t>(k)] = b[k];
  const double mean = t.mean();
  const double ss_tot = (t.array() - mean).square().sum();
  const double ss_res = (A * b - t).squaredNorm();
  fit.r2 = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 1.0;
  fit.pearson_d = Pearson(ds, ts);
  fit.pearson_v = Pearson(vs, ts);
  fit.samples = static_cast<int>(n);
  return fit;
}

}  // namespace silbench::experiments
