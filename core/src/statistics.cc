#include "silbench/core/statistics.h"

#include <algorithm>
#include <cmath>

#include "silbench/core/units.h"

namespace silbench {

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

double Max(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

namespace {
double SumOfSquares(const std::vector<double>& v, double mean) {
  double sum2 = 0;
  for (double x : v) sum2 += (x - mean) * (x - mean);
  return sum2;
}
}  // namespace

double Std(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::sqrt(SumOfSquares(v, Mean(v)) / static_cast<double>(v.size()));
}

double SampleStd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  return std::sqrt(SumOfSquares(v, Mean(v)) / static_cast<double>(v.size() - 1));
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(at));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}
namespace {

double Poly(const double* c, int n, double x) {
  double r = 0.0;
  for (int i = n - 1; i >= 0; --i) r = r * x + c[i];
  return r;
}

}  // namespace

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double NormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) return p <= 0.0 ? -INFINITY : INFINITY;
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - kLow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on the exact CDF.
  const double e = NormalCdf(x) - p;
  const double u = e * std::sqrt(2.0 * kPi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

ShapiroWilk ShapiroWilkTest(std::vector<double> x) {
  ShapiroWilk r;
  r.n = static_cast<int>(x.size());
  const int n = r.n;
  if (n < 3 || n > 5000) return r;
  std::sort(x.begin(), x.end());
  if (x.back() - x.front() <= 1e-12 * std::max(1.0, std::abs(x.front()))) return r;
  // The coefficients a_i (antisymmetric: a_{n+1-i} = -a_i).
  std::vector<double> a(static_cast<std::size_t>(n), 0.0);
  if (n == 3) {
    a[0] = -std::sqrt(0.5);
    a[2] = std::sqrt(0.5);
  } else {
    std::vector<double> m(static_cast<std::size_t>(n));
    double mm = 0.0;
    for (int i = 0; i < n; ++i) {
      m[static_cast<std::size_t>(i)] = NormalQuantile((i + 1 - 0.375) / (n + 0.25));
      mm += m[static_cast<std::size_t>(i)] * m[static_cast<std::size_t>(i)];
    }
    const double u = 1.0 / std::sqrt(static_cast<double>(n));
    static const double c1[] = {0.0, 0.221157, -0.147981, -2.071190, 4.434685, -2.706056};
    static const double c2[] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
    const double mn = m[static_cast<std::size_t>(n - 1)], mn1 = m[static_cast<std::size_t>(n - 2)];
    const double an = mn / std::sqrt(mm) + Poly(c1, 6, u);
    double phi;
    int first;  // a_i from m_i / sqrt(phi) for i in [first, n - first)
    if (n > 5) {
      const double an1 = mn1 / std::sqrt(mm) + Poly(c2, 6, u);
      phi = (mm - 2.0 * mn * mn - 2.0 * mn1 * mn1) / (1.0 - 2.0 * an * an - 2.0 * an1 * an1);
      a[static_cast<std::size_t>(n - 2)] = an1;
      a[1] = -an1;
      first = 2;
    } else {
      phi = (mm - 2.0 * mn * mn) / (1.0 - 2.0 * an * an);
      first = 1;
    }
    a[static_cast<std::size_t>(n - 1)] = an;
    a[0] = -an;
    for (int i = first; i < n - first; ++i)
      a[static_cast<std::size_t>(i)] = m[static_cast<std::size_t>(i)] / std::sqrt(phi);
  }
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= n;
  double num = 0.0, den = 0.0;
  for (int i = 0; i < n; ++i) {
    num += a[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
    den += (x[static_cast<std::size_t>(i)] - mean) * (x[static_cast<std::size_t>(i)] - mean);
  }
  r.w = std::min(1.0, num * num / den);
  r.valid = true;
  if (n == 3) {
    r.p = std::max(0.0, 6.0 / kPi * (std::asin(std::sqrt(r.w)) - std::asin(std::sqrt(0.75))));
    return r;
  }
  const double w1 = std::log(1.0 - r.w);
  double z;
  if (n <= 11) {
    const double nn = n;
    const double gamma = -2.273 + 0.459 * nn;
    const double mu = 0.5440 - 0.39978 * nn + 0.025054 * nn * nn - 0.0006714 * nn * nn * nn;
    const double sigma =
        std::exp(1.3822 - 0.77857 * nn + 0.062767 * nn * nn - 0.0020322 * nn * nn * nn);
    z = (-std::log(gamma - w1) - mu) / sigma;
  } else {
    const double l = std::log(static_cast<double>(n));
    const double mu = -1.5861 - 0.31082 * l - 0.083751 * l * l + 0.0038915 * l * l * l;
    const double sigma = std::exp(-0.4803 - 0.082676 * l + 0.0030302 * l * l);
    z = (w1 - mu) / sigma;
  }
  r.p = 1.0 - NormalCdf(z);
  return r;
}

}  // namespace silbench
