// The conveyor bench's physical world: belt, encoder, tube targets and laser through-beam
// sensors (paper 004 §2.3, sensor facts in shared/reference/sensors.md). Plain aggregates with
// defaults, SI units unless the name says otherwise; validated once, then read-only (BenchWorld
// keeps the per-run state). Keys reported by Validate() are those of the scene file
// ("belt.speed", "targets.list[2].y").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "silbench/sim/physics/physics_config.h"

namespace silbench::sim {

struct BeltConfig {
  double length = 5.0;            // m, along +x (the motion direction), centred on x = 0
  double width = 0.4;             // m, along y
  double thickness = 0.2;         // m (a thin belt box is numerically unstable in float)
  double top_z = 0.75;            // m, height of the belt surface above the floor
  double speed = 0.5;             // m/s, 0 .. 1 (set point)
  double ramp_time = 2.0;         // s, smoothstep start-up from rest to `speed`
  double ripple_amplitude = 0.0;  // m/s, sinusoidal speed ripple (scaled by the ramp)
  double ripple_frequency = 2.0;  // Hz
  double friction = 0.9;
  double restitution = 0.0;
  Eigen::Vector3d color{0.13, 0.13, 0.14};
  Eigen::Vector3d frame_color{0.55, 0.57, 0.60};  // the conveyor's static frame (aluminium)
  std::string asset = "belt.gltf";
  double texture_tile = 0.25;  // m of belt per texture repeat
  // Non-zero: a seeded procedural texture instead of the asset's (render/procedural_texture.h);
  // the scene key belt.texture_variant (the dataset randomiser sets it per sequence).
  std::uint64_t texture_variant = 0;
};

struct EncoderConfig {
  double pulses_per_metre = 10000.0;  // counts per metre of belt travel
  double window = 0.05;               // s, speed = counts in window / window
  // Speed resolution is 1 / (pulses_per_metre * window) m/s.
};

struct TargetSpec {  // one tube
  double x = 0.0;    // m, belt coordinate at belt position 0 (spawned when it reaches the belt)
  double y = 0.0;    // m, lateral offset on the belt
  double diameter = 0.07;  // m
  double height = 0.30;    // m
  double mass = 0.08;      // kg
  Eigen::Vector3d color{0.80, 0.70, 0.52};
};

struct TargetsConfig {
  int count = 10;         // tubes placed at `spacing`, the first at `first_x`
  double spacing = 1.5;   // m
  double first_x = -2.0;  // m (the belt's upstream end is at -length / 2)
  // Tubes are placed by hand: each counted tube's position varies uniformly by +-jitter/2
  // (seeded), so tubes meet the camera's frames at different phases.
  double spacing_jitter = 0.02;  // m
  TargetSpec tube;               // template for the counted tubes (x ignored)
  std::vector<TargetSpec> list;  // explicit tubes; when non-empty, replaces count/spacing
  double friction = 0.8;
  std::string asset = "tube.gltf";
  std::uint64_t texture_variant = 0;  // as BeltConfig::texture_variant, for every tube
};

struct BeamConfig {
  double z = 0.10;  // m above the belt surface
  double dx = 0.0;  // m offset along the belt from the beam plane
};

struct BeamSensorConfig {
  double x = 0.0;                  // m, the beam plane (parallel to the camera's optical axis)
  double response_delay_ms = 5.0;  // A0620: response < 10 ms
  double jitter_ms = 0.5;          // uniform, full width, per edge
  // The output switches only after the beam state has held this long (the receiver's
  // integration; it also removes one-step flickers of a grazing ray). <= response_delay_ms.
  double debounce_ms = 2.0;
  double overhang = 0.1;  // m, emitter/receiver distance beyond the belt edges
  std::vector<BeamConfig> beams{{0.10, 0.0}, {0.12, 0.0}};  // A0620 pair, 20 mm apart
};

struct BenchWorldConfig {
  PhysicsConfig physics;
  BeltConfig belt;
  EncoderConfig encoder;
  TargetsConfig targets;
  BeamSensorConfig beam_sensor;

  void Validate() const;  // ConfigError naming the first invalid key
};

// The tubes of a world in spawn order (ids are 1 + index), spacing jitter drawn from `seed`.
std::vector<TargetSpec> ResolveTargets(const BenchWorldConfig& config, std::uint64_t seed);

}  // namespace silbench::sim
