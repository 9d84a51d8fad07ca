// One validation contract for every module's config struct (Drake's CameraConfig habit):
//
//   void Validate() const;  // throws ConfigError naming the first invalid field
//
// The key is relative to the struct that validates ("hue_min"); a struct made of others
// validates each part under its section name (ValidateSection), so the key that reaches the
// scene loader is the dotted path of the scene file ("perception.detector.hue_min"), and the
// loader turns it into an InputError naming the file and the line. Configs are plain aggregates
// with defaults; once validated they are not modified (per-run state lives elsewhere).
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace silbench {

class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string key, std::string message)
      : std::invalid_argument(key + ": " + message),
        key_(std::move(key)),
        message_(std::move(message)) {}
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string key_;
  std::string message_;
};

// "section.key" ("key" when section is empty, "section" when key is empty).
std::string JoinKey(const std::string& section, const std::string& key);

// Runs config.Validate() with the keys it reports moved under `section`.
template <typename Config>
void ValidateSection(const std::string& section, const Config& config) {
  try {
    config.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(JoinKey(section, e.key()), e.message());
  }
}

// Runs config.Validate() with `prefix` prepended to the keys it reports, for configs whose fields
// sit flat in a section under a common prefix ("sgbm_" + "p1" → "sgbm_p1").
template <typename Config>
void ValidatePrefixed(const std::string& prefix, const Config& config) {
  try {
    config.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(prefix + e.key(), e.message());
  }
}

// For a component built from a config that must already be valid (the loader validated it):
// returns it, or throws std::logic_error naming the config and the key (a broken invariant).
template <typename Config>
const Config& RequireValid(const Config& config, const char* name) {
  try {
    config.Validate();
  } catch (const ConfigError& e) {
    throw std::logic_error(std::string("invalid ") + name + ": " + e.what());
  }
  return config;
}

// A [min, max] interval of a config (sampled per cluster, per sequence, ...).
struct Range {
  double min = 0.0, max = 0.0;
};

// The checks the Validate() functions are made of; each throws ConfigError(key, why).
namespace check {
std::string Number(double v);                                          // as messages print it
void InRange(const std::string& key, double v, double lo, double hi);  // finite, [lo, hi]
void Positive(const std::string& key, double v, double hi);            // finite, (0, hi]
void Color(const std::string& key, const Eigen::Vector3d& rgb);        // each in [0, 1]
void Vector(const std::string& key, const Eigen::Vector3d& v, double bound);     // |v_i| <= bound
void RangeWithin(const std::string& key, const Range& r, double lo, double hi);  // lo<=min<=max<=hi
// v not empty: ConfigError(key, "must name " + what) otherwise.
void NonEmpty(const std::string& key, const std::string& v, const char* what);
}  // namespace check

}  // namespace silbench
