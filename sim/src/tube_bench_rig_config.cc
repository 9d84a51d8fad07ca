#include "silbench/sim/tube_bench_rig_config.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "silbench/core/config_error.h"
#include "silbench/core/units.h"

namespace silbench::sim {

using check::InRange;

void CameraConfig::Validate() const {
  check::Vector("position", position, 100.0);
  check::Vector("look_at", look_at, 100.0);
  check::Vector("up", up, 100.0);
  if ((look_at - position).norm() < 1e-6) {
    throw ConfigError("look_at", "must differ from camera.position");
  }
  // At least 1 degree between them: a nearly parallel up vector leaves the image's roll to
  // rounding.
  if (up.norm() < 1e-9 ||
      (look_at - position).normalized().cross(up.normalized()).norm() < std::sin(M_PI / 180.0)) {
    throw ConfigError("up",
                      "must not be parallel to the viewing direction (at least 1 degree "
                      "between up and look_at - position)");
  }
  InRange("width", width, 16, 4096);
  InRange("height", height, 16, 4096);
  InRange("hfov_deg", hfov_deg, 10.0, 150.0);
  InRange("fps", fps, 1.0, 1000.0);
  InRange("first_frame_time", first_frame_time, 0.0, 1e5);
  InRange("exposure_ms", exposure_ms, 0.0, 1000.0 / fps);
  InRange("gain", gain, 1.0, imager.max_gain);
  ValidateSection("auto_exposure", auto_exposure);
  ValidateSection("imager", imager);
  if (lens_distortion) {
    static const char* const kNames[5] = {"k1", "k2", "p1", "p2", "k3"};
    for (int i = 0; i < 5; ++i) {
      InRange(std::string("distortion[") + std::to_string(i) + "] (" + kNames[i] + ")",
              distortion[static_cast<std::size_t>(i)], i == 2 || i == 3 ? -0.05 : -1.0,
              i == 2 || i == 3 ? 0.05 : 1.0);
    }
    // The radial map r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) must rise over the image (out to
    // 1.2 x its corner), or rays would fold back and the image could not be formed.
    const double half_w = 0.5 * width, half_h = 0.5 * height;
    const double fx = half_w / std::tan(0.5 * hfov_deg * kPi / 180.0);
    const double r_corner = std::hypot(half_w, half_h) / fx;
    const double k1 = distortion[0], k2 = distortion[1], k3 = distortion[4];
    for (int i = 1; i <= 100; ++i) {
      const double r2 = std::pow(1.2 * r_corner * i / 100.0, 2);
      if (1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + r2 * 7.0 * k3)) <= 0.05) {
        throw ConfigError("distortion",
                          "folds back inside the image (the radial map must rise "
                          "out to the corners): lower |k1|, |k2|, |k3|");
      }
    }
  }
  InRange("blur_subframes", blur_subframes, 1, 64);
  check::Positive("blur_max_step_px", blur_max_step_px, 100.0);
  InRange("rgb_noise_std", rgb_noise_std, 0.0, 50.0);
  InRange("near", near, 1e-3, 10.0);
  InRange("far", far, near * 2.0, 1000.0);
  const double longest_ms = exposure_mode == render::ExposureMode::kAuto
                                ? std::min(auto_exposure.max_ms, 1000.0 / fps)
                                : exposure_ms;
  if (1e-3 * longest_ms * 0.5 > first_frame_time) {
    throw ConfigError("first_frame_time", "must be at least half the (longest) exposure time");
  }
  ValidateSection("depth", depth);
}

void TubeBenchRigConfig::Validate() const {
  world.Validate();
  ValidateSection("camera", camera);
  ValidateSection("lighting", lighting);
  check::Color("scenery.floor_color", scenery.floor_color);
  check::Color("scenery.wall_color", scenery.wall_color);
  InRange("scenery.wall_y", scenery.wall_y, 0.5 * world.belt.width + 0.01, 100.0);
  check::NonEmpty("scenery.box_asset", scenery.box_asset, "a glTF file");
  if (scenery.props.size() > 256) throw ConfigError("scenery.props", "at most 256 props");
  for (std::size_t i = 0; i < scenery.props.size(); ++i) {
    if (scenery.props[i].shape != PropShape::kBox) {
      throw ConfigError("scenery.props[" + std::to_string(i) + "]",
                        "the tube bench's props are boxes");
    }
    ValidateSection("scenery.props[" + std::to_string(i) + "]", scenery.props[i]);
  }
}

}  // namespace silbench::sim
