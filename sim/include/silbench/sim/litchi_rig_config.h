// The cameras of the litchi picking bench and what they see around the cluster: the parallel
// stereo rig of papers 002/003, the D435-like RGB-D camera of papers 000/001 (facts in
// shared/reference/sensors.md), the lighting, the backdrop and static props. Plain aggregates
// with defaults, SI units unless the name says otherwise. Keys reported by Validate() are those
// of the scene file ("stereo.fx", "rgbd.depth.baseline").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "silbench/sim/render/gl_context.h"
#include "silbench/sim/render/sensor_noise.h"
#include "silbench/sim/stage_config.h"

namespace silbench::sim {

// The checkerboard a lab calibrates the stereo rig with, and how it is held: `poses` poses at
// about `distance_m` in front of the rig, spread over the common field of view and tilted up to
// `max_tilt_deg` (keys of the litchi scene's `stereo.calibration`).
struct CalibrationTargetConfig {
  int inner_cols = 9;  // inner corners (the board has one more square each way)
  int inner_rows = 6;
  double square_m = 0.02;
  int poses = 12;
  double distance_m = 1.0;
  double max_tilt_deg = 30.0;

  void Validate() const;  // ConfigError: inner_cols, ..., max_tilt_deg
};

// A parallel, rectified stereo pair: the left camera at `position`, the right one `baseline` to
// its right; both look along +y.
struct StereoRigConfig {
  Eigen::Vector3d position{-0.055, -1.0, 1.30};  // m, left camera centre
  int width = 1600, height = 1200;               // px
  double fx = 3636.0, fy = 3636.0;               // px (16 mm lens, 4.4 um pixels)
  double baseline = 0.110;                       // m
  // How the right camera is mounted off its nominal pose (the rig as built, drawn once from the
  // rig's seed): the images show it; the nominal calibration does not know it, a calibration by
  // procedure (`calibration`) estimates it.
  double error_rotation_deg = 0.0;
  double error_translation = 0.0;  // m
  CalibrationTargetConfig calibration;
  double rgb_noise_std = 2.0;  // DN

  // ConfigError: position, width, ..., rgb_noise_std, calibration.*
  void Validate() const;
};

// The RGB-D camera: its centre in the world (m), looking along +y; size in px, hfov in degrees.
struct LitchiRgbdConfig {
  Eigen::Vector3d position{0.0, -0.6, 1.30};
  int width = 1280, height = 720;
  double hfov_deg = 69.0;
  double rgb_noise_std = 2.0;
  render::DepthNoiseConfig depth{true, 0.050, 87.0, 0.08, 0.001, 0.28, 10.0, 0.05};

  // ConfigError: position, width, height, hfov_deg, ..., depth.*
  void Validate() const;
};

struct LitchiRigConfig {
  std::string assets_dir;  // fruit, stem, leaf and box .gltf
  StereoRigConfig stereo;
  LitchiRgbdConfig rgbd;
  LightingConfig lighting;
  render::GlBackend gl_backend = render::GlBackend::kAuto;  // render.backend
  Eigen::Vector3d background_color{0.78, 0.80, 0.82};       // a backdrop behind the cluster
  std::vector<PropConfig> props;  // static extras (the dataset randomiser's distractors, leaves)
  // Non-zero: seeded procedural textures (render/procedural_texture.h) for the fruits and for the
  // boxes (backdrop, props); the scene keys fruit_texture_variant, background_texture_variant.
  std::uint64_t fruit_texture_variant = 0;
  std::uint64_t background_texture_variant = 0;

  // assets_dir and the texture variants are not checked; props each as PropConfig::Validate.
  void Validate() const;  // stereo.*, rgbd.*, lighting.*, background_color
};

}  // namespace silbench::sim
