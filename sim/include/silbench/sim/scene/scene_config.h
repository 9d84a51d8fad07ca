// The validated description of a bench scene: plain aggregates with defaults, SI units unless the
// name says otherwise. Built once (from a scene file, see scene_loader.h), immutable afterwards;
// all per-run state lives in BenchWorld / TubeBenchRig.
//
// The defaults reproduce the trunk trigger bench of shared/papers/trunk_seek_test_bench_pta.txt
// §2.3 with the sensor facts of shared/reference/sensors.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "silbench/sim/scene/dataset_config.h"

namespace silbench::sim {

// Thrown by Validate(): names the offending key (dotted path, e.g. "belt.speed") and why.
struct ConfigError {
  std::string key;
  std::string message;
};

struct PhysicsConfig {
  double rate_hz = 1000.0;  // fixed step rate, 240 .. 10000
  double gravity = 9.81;    // m/s^2, downwards (-z)
};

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
  // set by the dataset randomiser, no scene-file key.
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

struct DepthNoiseConfig {
  bool enabled = true;
  double baseline = 0.095;      // m, D455 stereo baseline
  double hfov_deg = 87.0;       // depth imager FOV, sets f_px of the RMS model
  double subpixel = 0.08;       // px, matching error s of RMS_z = z^2 s / (f_px B)
  double quantization = 0.001;  // m (1 mm units)
  double min_range = 0.4;       // m; closer is invalid (0)
  double max_range = 6.0;       // m; farther is invalid (0)
  double edge_jump = 0.05;      // m; a pixel next to a jump larger than this is invalid; 0 = off
};

struct CameraConfig {
  Eigen::Vector3d position{0.0, -0.9, 0.92};  // m, world
  Eigen::Vector3d look_at{0.0, 0.0, 0.88};
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  int width = 848;         // px
  int height = 480;        // px
  double hfov_deg = 90.0;  // D455 RGB
  double fps = 30.0;
  double first_frame_time = 2.0;  // s, capture time of frame 0 (the end of the belt ramp)
  double exposure_ms = 8.0;
  bool motion_blur = true;
  // Sub-frames averaged over the exposure window: enough that the nearest belt surface moves at
  // most blur_max_step_px between two of them, at most blur_subframes.
  int blur_subframes = 8;
  double blur_max_step_px = 0.5;
  double rgb_noise_std = 2.0;  // DN (0..255), per channel; 0 = off
  double near = 0.05;          // m, GL clip planes
  double far = 20.0;
  DepthNoiseConfig depth;
};

struct LightingConfig {
  Eigen::Vector3d sun_direction{0.3, 0.7, -1.0};  // direction the light travels (world)
  Eigen::Vector3d sun_color{0.85, 0.82, 0.78};
  Eigen::Vector3d ambient{0.35, 0.36, 0.38};
};

// A static prop: a box or a leaf (litchi bench only) at a fixed pose, drawn but never labelled
// (instance ids kPropInstanceId + index). The dataset randomiser places distractors and
// occluders this way; no scene-file key yet.
struct PropConfig {
  std::string asset = "box.gltf";  // box.gltf or leaf.gltf, in the assets folder
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, the asset origin in the world
  Eigen::Vector3d size{0.1, 0.1, 0.1};                 // m, scales the unit asset
  double yaw_deg = 0.0;                                // about z
  double pitch_deg = 0.0;                              // about the rotated x
  Eigen::Vector3d color{0.5, 0.5, 0.5};
};
constexpr int kPropInstanceId = 4000;
// Asset frame -> world of a prop: translate(position) * Rz(yaw) * Rx(pitch) * scale(size).
Eigen::Matrix4d PropMatrix(const PropConfig& prop);

struct SceneryConfig {
  bool floor = true;
  Eigen::Vector3d floor_color{0.45, 0.44, 0.42};
  bool wall = true;
  double wall_y = 1.6;  // m, a lab wall behind the belt
  Eigen::Vector3d wall_color{0.72, 0.74, 0.76};
  std::string box_asset = "box.gltf";
  std::vector<PropConfig> props;  // boxes only on the tube bench
  // Non-zero: a procedural texture on the boxes (floor, wall, belt frame, props), 0.5 m a repeat.
  std::uint64_t texture_variant = 0;
};

// Settings of the perception stack and the edge device that runs it, as plain numbers: sim/ does
// not depend on perception/; experiments/ maps these onto the perception configs. Defaults match
// perception's (a test checks they agree).
struct DetectorSettings {                // ClassicalDetectorConfig
  double hue_min = 8.0, hue_max = 30.0;  // OpenCV hue 0..180 (wraps when hue_min > hue_max)
  double sat_min = 35.0, sat_max = 135.0;
  double val_min = 45.0, val_max = 255.0;
  int open_px = 3;
  int close_px = 5;
  double min_area_px = 150.0;
  double max_area_fraction = 0.5;
  double min_aspect = 0.05, max_aspect = 3.0;
  double min_score = 0.05;
  bool depth_gating = false;
  double min_depth = 0.3, max_depth = 3.0;
};

struct TrackerSettings {  // ByteTrackConfig (published ByteTrack defaults)
  double track_thresh = 0.5;
  double low_thresh = 0.1;
  double new_track_thresh = 0.6;
  double match_thresh = 0.8;
  double second_match_thresh = 0.5;
  double unconfirmed_match_thresh = 0.7;
  int track_buffer = 30;
  bool fuse_score = false;
};

struct TriggerSettings {
  // Virtual line AB in pixels [ax, ay, bx, by]; empty = vertical through the image centre.
  std::vector<double> line;
  std::string box = "kalman";  // which box the PTA uses: kalman or detection
};

struct DeviceSettings {      // the emulated edge device (paper 004: Jetson Orin NX)
  double latency_ms = 32.5;  // modelled processing time per frame; events are stamped after it
  double jitter_ms = 0.0;    // uniform, full width, per frame
  double budget_ms = 33.3;   // a frame whose processing time exceeds this is dropped
};

struct CalibrationSettings {  // fixed-latency calibration of §2.3
  int passes = 3;             // calibration targets passed at `speed` before the run; 0 = none
  double speed = 0.3;         // m/s, the known speed
};

struct PerceptionSettings {
  DetectorSettings detector;
  TrackerSettings tracker;
  TriggerSettings trigger;
  DeviceSettings device;
  CalibrationSettings calibration;
};

struct SceneConfig {
  std::uint64_t seed = 1;
  std::string source_file;  // the scene file (for messages)
  std::string assets_dir;   // absolute or relative to the working directory
  PhysicsConfig physics;
  BeltConfig belt;
  EncoderConfig encoder;
  TargetsConfig targets;
  BeamSensorConfig beam_sensor;
  CameraConfig camera;
  LightingConfig lighting;
  SceneryConfig scenery;
  PerceptionSettings perception;
  DatasetConfig dataset;

  // Throws ConfigError naming the first invalid field.
  void Validate() const;
};

// The tubes of a scene in spawn order (ids are 1 + index), spacing jitter applied (seeded).
std::vector<TargetSpec> ResolveTargets(const SceneConfig& config);

}  // namespace silbench::sim
