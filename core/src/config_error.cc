#include "silbench/core/config_error.h"

#include <cmath>
#include <sstream>

namespace silbench {

std::string JoinKey(const std::string& section, const std::string& key) {
  if (section.empty()) return key;
  if (key.empty()) return section;
  return key[0] == '[' ? section + key : section + "." + key;
}

namespace check {

std::string Number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void InRange(const std::string& key, double v, double lo, double hi) {
  if (!std::isfinite(v)) throw ConfigError(key, "must be a finite number, got " + Number(v));
  if (v < lo || v > hi) {
    throw ConfigError(key, "must be in [" + Number(lo) + ", " + Number(hi) + "], got " + Number(v));
  }
}

void Positive(const std::string& key, double v, double hi) {
  if (!std::isfinite(v)) throw ConfigError(key, "must be a finite number, got " + Number(v));
  if (!(v > 0.0) || v > hi) {
    throw ConfigError(key, "must be in (0, " + Number(hi) + "], got " + Number(v));
  }
}

void Color(const std::string& key, const Eigen::Vector3d& rgb) {
  for (int i = 0; i < 3; ++i) InRange(key + "[" + std::to_string(i) + "]", rgb[i], 0.0, 1.0);
}

void Vector(const std::string& key, const Eigen::Vector3d& v, double bound) {
  for (int i = 0; i < 3; ++i) InRange(key + "[" + std::to_string(i) + "]", v[i], -bound, bound);
}

void RangeWithin(const std::string& key, const Range& r, double lo, double hi) {
  InRange(key + ".min", r.min, lo, hi);
  InRange(key + ".max", r.max, r.min, hi);
}

void NonEmpty(const std::string& key, const std::string& v, const char* what) {
  if (v.empty()) throw ConfigError(key, std::string("must name ") + what);
}

}  // namespace check
}  // namespace silbench
