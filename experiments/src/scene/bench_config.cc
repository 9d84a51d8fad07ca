// Validate() of the bench-level configs: each part under its scene-file section, then the
// checks that join two parts.
#include <cmath>

#include "silbench/core/config_error.h"
#include "silbench/experiments/scene/litchi_bench_config.h"
#include "silbench/experiments/scene/tube_bench_config.h"

namespace silbench::experiments {

using check::InRange;
using check::Number;

void CalibrationConfig::Validate() const {
  InRange("passes", passes, 0, 1000);
  check::Positive("speed", speed, 1.0);
}

void TubeBenchConfig::Validate() const {
  rig.Validate();
  ValidateSection("perception", pipeline);
  ValidateSection("perception.device", device);
  ValidateSection("perception.calibration", calibration);
  ValidateSection("dataset", dataset);
  if (dataset.camera != DatasetCamera::kRgbd) {
    throw ConfigError("dataset.camera", std::string("must be one of rgbd, got '") +
                                            DatasetCameraName(dataset.camera) + "'");
  }
}

void TubeBenchConfig::ValidateDatasetRate() const {
  const double fps = rig.camera.fps;
  if (std::abs(fps / dataset.frame_stride - std::round(fps / dataset.frame_stride)) > 1e-9) {
    throw ConfigError("dataset.frame_stride",
                      "must divide camera.fps (" + Number(fps) +
                          ") so that sequences have a whole frame rate (MOTChallenge)");
  }
  if (fps / dataset.frame_stride < 1.0) {
    throw ConfigError("dataset.frame_stride", "must be at most camera.fps (" + Number(fps) +
                                                  "): dataset frames come at fps / stride >= 1 Hz");
  }
}

perception::PipelineCamera PipelineCameraOf(const sim::CameraConfig& camera) {
  return {camera.fps, camera.width, camera.height};
}

void PickingScoringConfig::Validate() const {
  check::Positive("r1", r1, 1.0);
  InRange("r2", r2, r1, 1.0);
  InRange("type_b_offset", type_b_offset, 0.0, 1.0);
}

void LitchiBenchConfig::Validate() const {
  world.Validate();
  rig.Validate();
  ValidateSection("picking", picking);
  ValidateSection("picking", scoring);
  const perception::SgbmConfig& sgbm = picking.sgbm;
  if (rig.stereo.width <= sgbm.min_disparity + sgbm.num_disparities + 100) {
    throw ConfigError("picking.sgbm_num_disparities",
                      "sgbm_min_disparity + sgbm_num_disparities must leave room in stereo.width");
  }
  ValidateSection("dataset", dataset);
}

}  // namespace silbench::experiments
