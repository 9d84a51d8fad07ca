// Drawing a plant's shape from a seed: what the cluster and orchard generators share. Private to
// sim/.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "silbench/core/config_error.h"  // Range
#include "silbench/core/units.h"
#include "silbench/sim/physics/physics_config.h"

namespace silbench::sim::detail {

using silbench::kPi;

inline double Deg(double d) { return d * kPi / 180.0; }

// Two unit vectors perpendicular to `d` and to each other.
inline void Basis(const Eigen::Vector3d& d, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d a =
      std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  *e1 = d.cross(a).normalized();
  *e2 = d.cross(*e1).normalized();
}

// `d` turned by `angle` towards the direction at `azimuth` around it.
inline Eigen::Vector3d Cone(const Eigen::Vector3d& d, double angle, double azimuth) {
  Eigen::Vector3d e1, e2;
  Basis(d, &e1, &e2);
  return (std::cos(angle) * d + std::sin(angle) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2))
      .normalized();
}

class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : rng_(seed) {}
  double U(double lo, double hi) { return lo + (hi - lo) * unit_(rng_); }
  double U(const Range& r) { return U(r.min, r.max); }
  int I(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

inline Eigen::Vector3d Vary(const Eigen::Vector3d& c, double spread, Sampler& s) {
  Eigen::Vector3d out;
  const double common = s.U(-spread, spread);
  for (int i = 0; i < 3; ++i)
    out[i] = std::clamp(c[i] * (1.0 + common + 0.3 * s.U(-spread, spread)), 0.0, 1.0);
  return out;
}

}  // namespace silbench::sim::detail
