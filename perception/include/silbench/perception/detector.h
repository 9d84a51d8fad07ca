// A detector turns one camera frame (pixels, intrinsics, time; never ground truth) into boxes
// with a confidence and a class. Implementations: ClassicalDetector (colour segmentation);
// learned detectors (ONNX) come later behind the same interface.
#pragma once

#include <string>
#include <vector>

#include "silbench/core/sensor_frame.h"
#include "silbench/perception/detection.h"

namespace silbench::perception {

class Detector {
 public:
  virtual ~Detector() = default;
  // Boxes in `frame`'s pixels. The built-in detectors throw std::invalid_argument for a frame
  // without RGB pixels; ExternalDetector throws DutError on any fault of its process.
  virtual std::vector<Detection> Detect(const SensorFrame& frame) const = 0;
  virtual std::string Name() const = 0;
};

}  // namespace silbench::perception
