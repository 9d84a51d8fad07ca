// Undistorts camera frames with the camera's own reported distortion (what a robot that knows its
// lens calibration does before detection): colour by bilinear interpolation, depth by nearest
// neighbour, onto the same fx, fy, cx, cy; the result's intrinsics have zero distortion. The
// remap tables are built on the first frame and rebuilt only when the intrinsics change.
#pragma once

#include <memory>

#include "silbench/core/sensor_frame.h"

namespace silbench::perception {

class FrameUndistorter {
 public:
  FrameUndistorter();
  ~FrameUndistorter();
  FrameUndistorter(const FrameUndistorter&) = delete;
  FrameUndistorter& operator=(const FrameUndistorter&) = delete;

  // The frame as an ideal pinhole would have seen it (a copy of `frame` when it has no distortion).
  // rgb and depth (when present) must be the intrinsics' width x height; not checked.
  SensorFrame Undistort(const SensorFrame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::perception
