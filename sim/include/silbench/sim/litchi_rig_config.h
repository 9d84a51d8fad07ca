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

#include "silbench/sim/render/colour_camera.h"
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
  // The board as made (physical imaging only; drawn once from the rig's seed): the standard
  // deviation of its bow along each side (m, the centre against the edges: a print mounted on
  // foam board) and of its print's scale along each side (relative; the squares are assumed
  // square_m).
  double flatness_m = 5.0e-4;
  double print_scale = 1.0e-3;

  void Validate() const;  // ConfigError: inner_cols, ..., max_tilt_deg, flatness_m, print_scale
};

// How far each camera of the pair as built is off its nominal design (physical imaging only):
// drawn once from the rig's seed, Gaussian with these standard deviations, clipped at 3 of them.
// The images show it; the nominal calibration does not know it, the calibration by procedure
// (`calibration`) estimates it. Keys: `stereo.tolerances.*`.
struct StereoTolerancesConfig {
  double focal = 0.005;             // relative, each lens's focal length
  double principal_point_px = 8.0;  // each optical centre's offset from the image centre, x and y
  double k1 = 0.005;                // each lens's k1 about the nominal distortion's
  double decentering = 2.0e-4;      // each lens's p1 and p2
  double rotation_deg = 0.1;        // the right camera's mounting, about each axis
  double translation_m = 3.0e-4;    // the right camera's mounting, along each axis

  void Validate() const;  // ConfigError: focal, principal_point_px, ...
};

// The colour camera of the pair (MV-EM200C class: a 1/1.8" CCD of 4.4 um pixels, a 16 mm lens;
// values and sources in docs/error_sources.md).
render::ColourCameraConfig StereoCameraDefaults();

// A parallel stereo pair: the left camera at `position`, the right one `baseline` to its right;
// both look along +y. Nominally rectified; as built (physical imaging) each camera has its own
// lens distortion, focal length and centre, and the right one its mounting error.
struct StereoRigConfig {
  Eigen::Vector3d position{-0.055, -1.0, 1.30};  // m, left camera centre
  int width = 1600, height = 1200;               // px
  double fx = 3636.0, fy = 3636.0;               // px (16 mm lens, 4.4 um pixels)
  double baseline = 0.110;                       // m
  // An extra mounting error of the right camera, of this size in a direction drawn once from the
  // rig's seed (on top of the tolerances'; in ideal imaging too).
  double error_rotation_deg = 0.0;
  double error_translation = 0.0;  // m
  StereoTolerancesConfig tolerances;
  CalibrationTargetConfig calibration;
  render::ColourCameraConfig camera = StereoCameraDefaults();  // both cameras

  // ConfigError: position, width, ..., tolerances.*, calibration.*, and the camera's keys
  // (imaging, exposure_mode, imager.*, ...) directly under the section.
  void Validate() const;
};

// The colour camera of a D435 (an OV2740 rolling-shutter imager of 1.4 um pixels behind an f/2
// lens; its colour stream reports zero distortion).
render::ColourCameraConfig RgbdCameraDefaults();

// The depth of a D435 (stereo_depth.h: correlated matching error, stereo shadow, flying pixels).
render::DepthNoiseConfig RgbdDepthDefaults();

// The RGB-D camera: its centre in the world (m), looking along +y; size in px, hfov in degrees.
struct LitchiRgbdConfig {
  Eigen::Vector3d position{0.0, -0.6, 1.30};
  int width = 1280, height = 720;
  double hfov_deg = 69.0;
  render::ColourCameraConfig camera = RgbdCameraDefaults();
  render::DepthNoiseConfig depth = RgbdDepthDefaults();

  // ConfigError: position, width, height, hfov_deg, the camera's keys, depth.*
  void Validate() const;
};

// How the plants and the orchard are drawn (the scene key `look`): real (sim/src/litchi_look.h:
// fruits round, ovoid or heart-shaped along their pedicels, their skin plated, mottled and glossy,
// half-mature ones green with a red blush; the rachis woody; the orchard's ground grass and
// litter, its sky a gradient with clouds and the sun's disc) or reference (the look before it,
// kept as the reference: spheres with fruit.gltf's skin in their class colour, thin stems, flat
// ground and sky).
enum class LitchiLook { kReference, kReal };

struct LitchiRigConfig {
  std::string assets_dir;  // fruit, stem, leaf and box .gltf
  LitchiLook look = LitchiLook::kReal;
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
