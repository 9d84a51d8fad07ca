// A learned instance segmenter: a user's YOLOv8-seg / YOLO11-seg model exported to ONNX, run with
// OpenCV DNN on the CPU (the instance masks of the picking method `normals`, the YOLACT paper's
// per-fruit masks, when picking.segmenter says kind: onnx).
//
// The image goes in as for OnnxDetector (letterbox or stretch to the square input, RGB floats in
// [0, 1]). The model has two outputs, told apart by their rank:
//   - detections [1, 4 + C + M, N]: rows cx, cy, w, h (input pixels), C class scores (after the
//     sigmoid), M mask coefficients;
//   - prototypes [1, M, H, W], the input's grid at H x W (a quarter of it in Ultralytics' models).
// Each anchor takes its best kept class; anchors at or below conf_thresh are dropped and NMS runs
// per class (OnnxDetector's rules). An instance's mask is sigmoid(coefficients . prototypes),
// sampled bilinearly at each image pixel's centre inside its box, at or above mask_threshold (as
// Ultralytics' process_mask: the masks upsampled, cropped to the box, thresholded at 0.5).
// Stock Ultralytics exports do not load in OpenCV 4.6 as written (docs/onnx_detector.md); the
// detection converter tools/onnx_for_opencv.py is untested on seg exports.
//
// The net is loaded once; Segment() runs it (not thread-safe: one segmenter per thread).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "silbench/core/image.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/onnx_detector.h"
#include "silbench/perception/picking/fruit_instances.h"

namespace silbench::perception {

struct OnnxSegmenterConfig {
  // model, input_size, classes, conf_thresh, nms_thresh, max_detections, resize, threads (its
  // layout is not used: the segmentation layout is the only one).
  OnnxDetectorConfig net;
  double mask_threshold = 0.5;  // of the sigmoid, in (0, 1)

  void Validate() const;  // ConfigError naming the field
};

// One instance: its detection (image pixels) and its mask as a fruit instance (pixels in
// row-major order, their box, the inscribed disc's centre and radius).
struct SegmentedInstance {
  Detection detection;
  FruitInstance mask;
};

class OnnxSegmenter {
 public:
  // Loads the model and runs it once on a blank input. Throws InputError naming the model file:
  // unreadable, not ONNX, an op OpenCV cannot import, a forward that fails at input_size, no
  // prototype output [1, M, H, W] or no detection output [1, 4 + C + M, N] with C >= 1, a kept
  // class id the model does not have. `config` must be valid.
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit OnnxSegmenter(const OnnxSegmenterConfig& config);
  ~OnnxSegmenter();
  OnnxSegmenter(const OnnxSegmenter&) = delete;
  OnnxSegmenter& operator=(const OnnxSegmenter&) = delete;

  // The instances by decreasing score (those whose mask holds no pixel are left out).
  // std::invalid_argument for an empty or non-RGB image.
  std::vector<SegmentedInstance> Segment(const ImageRgb8& rgb) const;

  int num_classes() const { return num_classes_; }
  int num_masks() const { return num_masks_; }
  const OnnxSegmenterConfig& config() const { return config_; }

 private:
  struct Net;
  OnnxSegmenterConfig config_;
  std::unique_ptr<Net> net_;
  int num_classes_ = 0, num_masks_ = 0;
};

}  // namespace silbench::perception
