#include "silbench/perception/picking/picking_config.h"

#include "silbench/core/config_error.h"

namespace silbench::perception {

const char* PickingMethodName(PickingMethod method) {
  switch (method) {
    case PickingMethod::kMidline:
      return "midline";
    case PickingMethod::kNormals:
      return "normals";
    default:
      return "kmeans_harris";
  }
}

const char* StereoCalibrationSourceName(StereoCalibrationSource source) {
  return source == StereoCalibrationSource::kNominal ? "nominal" : "procedure";
}

void PickingConfig::Validate() const {
  method.Validate();
  check::InRange("midline_height", midline_height, 0.0, 3.0);
  ValidatePrefixed("sgbm_", sgbm);
  ValidatePrefixed("disparity_", disparity);
  check::InRange("fruit_radius_offset", fruit_radius_offset, 0.0, 0.1);
  check::InRange("rgbd_depth_band", rgbd_depth_band, 0.005, 1.0);
  ValidatePrefixed("fruit_", fruit_split);
  ValidatePrefixed("normals_", normals);
  if (segmenter_kind == SegmenterKind::kOnnx) {
    if (segmenter.net.model.empty())
      throw ConfigError("segmenter.model", "missing: kind onnx needs a model");
    ValidatePrefixed("segmenter.", segmenter);
  }
  check::InRange("pixel_scale", stereo_pixel_scale, 0.01, 100.0);
  check::InRange("pixel_scale", rgbd_pixel_scale, 0.01, 100.0);
}

}  // namespace silbench::perception
