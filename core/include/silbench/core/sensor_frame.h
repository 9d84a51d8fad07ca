// What a camera delivers to perception: pixels, intrinsics, pose and the capture time.
// Nothing here is ground truth.
#pragma once

#include <cstdint>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/core/sim_time.h"

namespace silbench {

// A plain aggregate that nothing validates; depth is empty when the camera gives none.
struct SensorFrame {
  std::int64_t index = 0;
  SimTime t_capture = 0;  // mid-exposure time on the simulation clock
  ImageRgb8 rgb;          // 3 channels
  DepthImage depth;       // metres, aligned to rgb, 0 where invalid
  CameraModel camera;
  double belt_speed_encoder_mps = 0.0;  // encoder reading at t_capture (bench telemetry)
  // The camera's frame metadata (as a RealSense reports it): exposure time and analog gain;
  // 0 s when the camera does not say.
  double exposure_s = 0.0;
  double gain = 1.0;
};

}  // namespace silbench
