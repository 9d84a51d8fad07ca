#include "silbench/sim/litchi_rig_config.h"

#include "silbench/core/config_error.h"

namespace silbench::sim {

using check::InRange;
using check::Positive;

void CalibrationTargetConfig::Validate() const {
  InRange("inner_cols", inner_cols, 3, 50);
  InRange("inner_rows", inner_rows, 3, 50);
  if (inner_cols % 2 == inner_rows % 2) {
    throw ConfigError("inner_rows", "one of inner_cols and inner_rows must be odd, the other even");
  }
  InRange("square_m", square_m, 0.002, 1.0);
  InRange("poses", poses, 3, 200);
  InRange("distance_m", distance_m, 0.1, 50.0);
  InRange("max_tilt_deg", max_tilt_deg, 0.0, 60.0);
}

void StereoRigConfig::Validate() const {
  check::Vector("position", position, 100.0);
  InRange("width", width, 16, 8192);
  InRange("height", height, 16, 8192);
  Positive("fx", fx, 1e5);
  Positive("fy", fy, 1e5);
  Positive("baseline", baseline, 5.0);
  InRange("error_rotation_deg", error_rotation_deg, 0.0, 10.0);
  InRange("error_translation", error_translation, 0.0, 0.1);
  InRange("rgb_noise_std", rgb_noise_std, 0.0, 50.0);
  ValidateSection("calibration", calibration);
}

void LitchiRgbdConfig::Validate() const {
  check::Vector("position", position, 100.0);
  InRange("width", width, 16, 8192);
  InRange("height", height, 16, 8192);
  InRange("hfov_deg", hfov_deg, 10.0, 150.0);
  InRange("rgb_noise_std", rgb_noise_std, 0.0, 50.0);
  ValidateSection("depth", depth);
}

void LitchiRigConfig::Validate() const {
  ValidateSection("stereo", stereo);
  ValidateSection("rgbd", rgbd);
  ValidateSection("lighting", lighting);
  check::Color("background_color", background_color);
  if (props.size() > 256) throw ConfigError("props", "at most 256 props");
  for (std::size_t i = 0; i < props.size(); ++i) {
    ValidateSection("props[" + std::to_string(i) + "]", props[i]);
  }
}

}  // namespace silbench::sim
