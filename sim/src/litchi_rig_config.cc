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
  InRange("flatness_m", flatness_m, 0.0, 0.01);
  InRange("print_scale", print_scale, 0.0, 0.05);
}

void StereoTolerancesConfig::Validate() const {
  InRange("focal", focal, 0.0, 0.1);
  InRange("principal_point_px", principal_point_px, 0.0, 100.0);
  InRange("k1", k1, 0.0, 0.2);
  InRange("decentering", decentering, 0.0, 0.01);
  InRange("rotation_deg", rotation_deg, 0.0, 2.0);
  InRange("translation_m", translation_m, 0.0, 0.01);
}

namespace {

// A colour camera of this imager (pixel pitch, QE at 555 nm, full well, read noise) behind a
// lens of this f-number (transmission 0.9), analog gain up to 16.
render::ColourCameraConfig CameraOf(double pixel_um, double qe, double full_well_e,
                                    double read_noise_e, double f_number) {
  render::ColourCameraConfig c;
  c.imager.pixel_um = pixel_um;
  c.imager.quantum_efficiency = qe;
  c.imager.full_well_e = full_well_e;
  c.imager.read_noise_e = read_noise_e;
  c.imager.f_number = f_number;
  c.imager.lens_transmission = 0.9;
  c.imager.max_gain = 16.0;
  return c;
}

}  // namespace

render::ColourCameraConfig StereoCameraDefaults() {
  render::ColourCameraConfig c = CameraOf(4.4, 0.45, 9000.0, 10.0, 4.0);
  c.auto_exposure.min_ms = 0.02;
  c.auto_exposure.max_ms = 16.0;  // 60 frames/s
  c.psf_sigma_px = 0.5;
  c.distortion = {-0.04, 0.0, 0.0, 0.0, 0.0};
  return c;
}

render::ColourCameraConfig RgbdCameraDefaults() {
  render::ColourCameraConfig c = CameraOf(1.4, 0.6, 4500.0, 2.5, 2.0);
  c.auto_exposure.min_ms = 0.1;
  c.auto_exposure.max_ms = 30.0;
  c.psf_sigma_px = 0.6;
  c.distortion = {-0.0022, 0.0, 0.0, 0.0, 0.0};  // about 1 px at the corners
  c.reports_distortion = false;
  c.rolling_shutter_ms = 25.0;
  return c;
}

render::DepthNoiseConfig RgbdDepthDefaults() {
  render::DepthNoiseConfig d{true, 0.050, 87.0, 0.08, 0.001, 0.28, 10.0, 0.05};
  d.model = render::DepthNoiseConfig::Model::kStereoMatching;
  return d;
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
  ValidateSection("tolerances", tolerances);
  ValidateSection("calibration", calibration);
  camera.Validate();
}

void LitchiRgbdConfig::Validate() const {
  check::Vector("position", position, 100.0);
  InRange("width", width, 16, 8192);
  InRange("height", height, 16, 8192);
  InRange("hfov_deg", hfov_deg, 10.0, 150.0);
  camera.Validate();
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
