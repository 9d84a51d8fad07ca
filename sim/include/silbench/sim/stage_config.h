// What both rigs' scenes are lit by and dressed with: the lighting and static props (boxes,
// leaves). Plain aggregates with defaults; the renderer draws them, nothing simulates them.
#pragma once

#include <Eigen/Core>

namespace silbench::sim {

struct LightingConfig {
  Eigen::Vector3d sun_direction{0.3, 0.7, -1.0};  // direction the light travels (world)
  Eigen::Vector3d sun_color{0.85, 0.82, 0.78};
  Eigen::Vector3d ambient{0.35, 0.36, 0.38};
  // What a rendered value of 1.0 means in light: the illuminance of a white Lambertian surface
  // receiving the whole sun_color + ambient (lux). A lit lab is about 500 lx (EN 12464-1 asks
  // 500 for laboratories), an overcast orchard 10 000, full sun 100 000. Sets the imager's
  // exposure and noise (render/imager.h).
  double illuminance_lux = 500.0;
  // Hard shadows of the sun cast by the targets onto the scenery (the tube bench's belt, floor
  // and wall; the litchi rig draws none yet).
  bool shadows = true;

  void Validate() const;  // ConfigError: sun_direction, sun_color[i], ambient[i], illuminance_lux
};

// The shapes a prop can have: a box (box.gltf) or a leaf (leaf.gltf, litchi bench only).
enum class PropShape { kBox, kLeaf };
const char* PropAssetName(PropShape shape);  // the asset file in the assets folder

// A static prop at a fixed pose, drawn but never labelled (instance ids kPropInstanceId +
// index). The dataset randomiser places distractors and occluders this way; no scene-file key
// yet.
struct PropConfig {
  PropShape shape = PropShape::kBox;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, the asset origin in the world
  Eigen::Vector3d size{0.1, 0.1, 0.1};                 // m, scales the unit asset
  double yaw_deg = 0.0;                                // about z
  double pitch_deg = 0.0;                              // about the rotated x
  Eigen::Vector3d color{0.5, 0.5, 0.5};

  // ConfigError: position (|x| <= 100 m), size (each in (0, 100] m), yaw_deg and pitch_deg
  // (within +-360), color (each in [0, 1]).
  void Validate() const;
};
constexpr int kPropInstanceId = 4000;
// Asset frame -> world of a prop: translate(position) * Rz(yaw) * Rx(pitch) * scale(size).
Eigen::Matrix4d PropMatrix(const PropConfig& prop);

}  // namespace silbench::sim
