// Closest distance between two 3D segments (Ericson, Real-Time Collision Detection §5.1.9).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

namespace silbench::sim::internal {

inline double SegmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                     const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1;
  const Eigen::Vector3d d2 = q2 - p2;
  const Eigen::Vector3d r = p1 - p2;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kEps = 1e-18;
  double s = 0.0;
  double t = 0.0;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

// True when segment p→q intersects the solid finite cylinder with centre c, unit axis a,
// radius r and half-height hh (exact: infinite-cylinder quadratic clipped by the end slabs).
inline bool SegmentHitsCylinder(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                const Eigen::Vector3d& c, const Eigen::Vector3d& a, double r,
                                double hh) {
  const Eigen::Vector3d d = q - p;
  const Eigen::Vector3d m = p - c;
  double lo = 0.0;
  double hi = 1.0;
  // Slab |(m + s d) . a| <= hh.
  const double md = m.dot(a);
  const double dd = d.dot(a);
  if (std::abs(dd) < 1e-15) {
    if (std::abs(md) > hh) return false;
  } else {
    double s0 = (-hh - md) / dd;
    double s1 = (hh - md) / dd;
    if (s0 > s1) std::swap(s0, s1);
    lo = std::max(lo, s0);
    hi = std::min(hi, s1);
    if (lo > hi) return false;
  }
  // Radial |(m + s d) - ((m + s d) . a) a|^2 <= r^2.
  const Eigen::Vector3d mr = m - md * a;
  const Eigen::Vector3d dr = d - dd * a;
  const double A = dr.squaredNorm();
  const double B = 2.0 * mr.dot(dr);
  const double C = mr.squaredNorm() - r * r;
  if (A < 1e-30) return C <= 0.0;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  const double s0 = (-B - sq) / (2.0 * A);
  const double s1 = (-B + sq) / (2.0 * A);
  return std::max(lo, s0) <= std::min(hi, s1);
}

}  // namespace silbench::sim::internal
