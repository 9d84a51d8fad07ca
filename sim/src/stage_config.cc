#include "silbench/sim/stage_config.h"

#include <Eigen/Geometry>

#include "silbench/core/config_error.h"
#include "silbench/core/units.h"

namespace silbench::sim {

void LightingConfig::Validate() const {
  check::Vector("sun_direction", sun_direction, 1e3);
  if (sun_direction.norm() < 1e-9) {
    throw ConfigError("sun_direction", "must not be the zero vector");
  }
  for (int i = 0; i < 3; ++i) {
    check::InRange("sun_color[" + std::to_string(i) + "]", sun_color[i], 0.0, 4.0);
    check::InRange("ambient[" + std::to_string(i) + "]", ambient[i], 0.0, 4.0);
  }
  check::InRange("illuminance_lux", illuminance_lux, 0.1, 2.0e5);
}

void PropConfig::Validate() const {
  check::Vector("position", position, 100.0);
  for (int i = 0; i < 3; ++i) check::Positive("size[" + std::to_string(i) + "]", size[i], 100.0);
  check::InRange("yaw_deg", yaw_deg, -360.0, 360.0);
  check::InRange("pitch_deg", pitch_deg, -360.0, 360.0);
  check::Color("color", color);
}

const char* PropAssetName(PropShape shape) {
  return shape == PropShape::kLeaf ? "leaf.gltf" : "box.gltf";
}

Eigen::Matrix4d PropMatrix(const PropConfig& prop) {
  constexpr double kDeg = kPi / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(prop.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(prop.pitch_deg * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.block<3, 3>(0, 0) = R * prop.size.asDiagonal();
  X.block<3, 1>(0, 3) = prop.position;
  return X;
}

}  // namespace silbench::sim
