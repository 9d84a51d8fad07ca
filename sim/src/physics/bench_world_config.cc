#include "silbench/sim/physics/bench_world_config.h"

#include <cmath>
#include <random>

#include "silbench/core/config_error.h"
#include "silbench/core/random.h"

namespace silbench::sim {
namespace {

using check::InRange;
using check::Number;

void CheckTube(const std::string& key, const TargetSpec& t, const BeltConfig& belt, bool check_x) {
  if (check_x) InRange(key + ".x", t.x, -1e4, 0.5 * belt.length);
  InRange(key + ".y", t.y, -0.5 * belt.width, 0.5 * belt.width);
  InRange(key + ".diameter", t.diameter, 0.005, 0.5);
  InRange(key + ".height", t.height, 0.01, 2.0);
  InRange(key + ".mass", t.mass, 0.001, 50.0);
  check::Color(key + ".color", t.color);
  if (std::abs(t.y) + 0.5 * t.diameter > 0.5 * belt.width) {
    throw ConfigError(key + ".y", "the tube (y " + Number(t.y) + ", diameter " +
                                      Number(t.diameter) + ") does not fit on the belt (width " +
                                      Number(belt.width) + ")");
  }
}

void CheckBelt(const BeltConfig& belt) {
  InRange("belt.length", belt.length, 1.0, 20.0);
  InRange("belt.width", belt.width, 0.05, 5.0);
  InRange("belt.thickness", belt.thickness, 0.05, 1.0);
  InRange("belt.top_z", belt.top_z, belt.thickness, 5.0);
  InRange("belt.speed", belt.speed, 0.0, 1.0);
  InRange("belt.ramp_time", belt.ramp_time, 0.0, 60.0);
  InRange("belt.ripple_amplitude", belt.ripple_amplitude, 0.0, 0.1);
  InRange("belt.ripple_frequency", belt.ripple_frequency, 0.0, 100.0);
  InRange("belt.friction", belt.friction, 0.0, 2.0);
  InRange("belt.restitution", belt.restitution, 0.0, 1.0);
  check::Color("belt.color", belt.color);
  check::Color("belt.frame_color", belt.frame_color);
  check::Positive("belt.texture_tile", belt.texture_tile, 100.0);
  check::NonEmpty("belt.asset", belt.asset, "a glTF file");
}

void CheckTargets(const TargetsConfig& targets, const BeltConfig& belt) {
  InRange("targets.count", targets.count, 0, 100000);
  InRange("targets.spacing", targets.spacing, 0.05, 100.0);
  InRange("targets.first_x", targets.first_x, -1e4, 0.5 * belt.length);
  InRange("targets.spacing_jitter", targets.spacing_jitter, 0.0, 0.5 * targets.spacing);
  InRange("targets.friction", targets.friction, 0.0, 2.0);
  check::NonEmpty("targets.asset", targets.asset, "a glTF file");
  CheckTube("targets.tube", targets.tube, belt, false);
  if (targets.tube.diameter + 0.01 + targets.spacing_jitter > targets.spacing) {
    throw ConfigError("targets.spacing", "must exceed the tube diameter " +
                                             Number(targets.tube.diameter) + " by 1 cm, got " +
                                             Number(targets.spacing));
  }
  if (targets.list.size() > 100000) {
    throw ConfigError("targets.list",
                      "at most 100000 targets, got " + std::to_string(targets.list.size()));
  }
  for (std::size_t i = 0; i < targets.list.size(); ++i) {
    CheckTube("targets.list[" + std::to_string(i) + "]", targets.list[i], belt, true);
  }
}

constexpr std::size_t kMaxBeams = 64;

void CheckBeamSensor(const BeamSensorConfig& s, const BeltConfig& belt) {
  InRange("beam_sensor.x", s.x, -0.5 * belt.length, 0.5 * belt.length);
  if (!std::isfinite(s.response_delay_ms) || s.response_delay_ms < 0.0 ||
      s.response_delay_ms >= 10.0) {
    throw ConfigError(
        "beam_sensor.response_delay_ms",
        "must be in [0, 10) (A0620 response < 10 ms), got " + Number(s.response_delay_ms));
  }
  InRange("beam_sensor.jitter_ms", s.jitter_ms, 0.0, 2.0 * s.response_delay_ms);
  if (s.response_delay_ms + 0.5 * s.jitter_ms >= 10.0) {
    throw ConfigError("beam_sensor.jitter_ms", "delay + jitter/2 must stay below 10 ms");
  }
  InRange("beam_sensor.debounce_ms", s.debounce_ms, 0.0, s.response_delay_ms);
  InRange("beam_sensor.overhang", s.overhang, 0.0, 2.0);
  if (s.beams.empty()) throw ConfigError("beam_sensor.beams", "needs at least one beam");
  if (s.beams.size() > kMaxBeams) {
    throw ConfigError("beam_sensor.beams", "at most " + std::to_string(kMaxBeams) +
                                               " beams (a through-beam array), got " +
                                               std::to_string(s.beams.size()));
  }
  for (std::size_t i = 0; i < s.beams.size(); ++i) {
    const std::string k = "beam_sensor.beams[" + std::to_string(i) + "]";
    InRange(k + ".z", s.beams[i].z, 0.001, 2.0);
    InRange(k + ".dx", s.beams[i].dx, -0.5, 0.5);
  }
}

}  // namespace

void PhysicsConfig::Validate() const {
  InRange("rate_hz", rate_hz, 240.0, 10000.0);
  InRange("gravity", gravity, 0.0, 100.0);
}

void BenchWorldConfig::Validate() const {
  ValidateSection("physics", physics);
  CheckBelt(belt);
  InRange("encoder.pulses_per_metre", encoder.pulses_per_metre, 1.0, 1e7);
  InRange("encoder.window", encoder.window, 1.0 / physics.rate_hz, 10.0);
  CheckTargets(targets, belt);
  CheckBeamSensor(beam_sensor, belt);
}

std::vector<TargetSpec> ResolveTargets(const BenchWorldConfig& config, std::uint64_t seed) {
  const TargetsConfig& t = config.targets;
  if (!t.list.empty()) return t.list;
  std::vector<TargetSpec> out;
  out.reserve(static_cast<std::size_t>(t.count));
  std::mt19937_64 rng(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kTargetPlacement)));
  std::uniform_real_distribution<double> jitter(-0.5 * t.spacing_jitter, 0.5 * t.spacing_jitter);
  for (int i = 0; i < t.count; ++i) {
    TargetSpec s = t.tube;
    s.x = t.first_x - t.spacing * i + (t.spacing_jitter > 0.0 ? jitter(rng) : 0.0);
    out.push_back(s);
  }
  return out;
}

}  // namespace silbench::sim
