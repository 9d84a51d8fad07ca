// A learned detector: a user's YOLO model exported to ONNX, run with OpenCV DNN on the CPU.
//
// The frame is resized to the model's square input the way Ultralytics predicts (a letterbox:
// aspect kept, grey 114 padding, centred; or a plain stretch), given as RGB floats in [0, 1]
// (NCHW), and the output decoded from its shape:
//   - Ultralytics YOLOv8 / YOLO11: [1, 4 + C, N], rows cx, cy, w, h (input pixels) then C class
//     scores (after the sigmoid);
//   - YOLOv5-style: [1, N, 5 + C], columns cx, cy, w, h, objectness, C class probabilities
//     (score = objectness x class probability);
//   - an instance segmentation model of either layout (a second output [1, M, H, W] of mask
//     prototypes, M coefficients after the class scores): its boxes, the masks ignored
//     (OnnxSegmenter reads them).
// Each anchor takes its best class; anchors at or below conf_thresh or of a class not kept are
// dropped, the boxes mapped back to image pixels (clipped to the image) and NMS run per class,
// as Ultralytics' non_max_suppression does. Stock Ultralytics exports need
// tools/onnx_for_opencv.py first (Debian 12's OpenCV 4.6 cannot import them as written).
//
// The net is loaded once, when the detector is built; Detect() runs it (not thread-safe: one
// detector per thread). OpenCV's thread count is process-wide: `threads` sets it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "silbench/perception/detector.h"

namespace silbench::perception {

enum class YoloLayout { kAuto, kV8, kV5 };
const char* YoloLayoutName(YoloLayout layout);  // auto, v8, v5

enum class ResizeMode { kLetterbox, kStretch };
const char* ResizeModeName(ResizeMode mode);  // letterbox, stretch

struct OnnxDetectorConfig {
  std::string model;         // the .onnx file (the scene loader resolves the path)
  int input_size = 320;      // the model's square input side (Ultralytics' imgsz)
  std::vector<int> classes;  // class ids to keep; empty = all
  double conf_thresh = 0.1;  // ByteTrack's low bucket starts at 0.1
  double nms_thresh = 0.7;   // IoU above which a lower-scored box of its class is dropped
  int max_detections = 300;  // per frame, after NMS
  ResizeMode resize = ResizeMode::kLetterbox;
  YoloLayout layout = YoloLayout::kAuto;  // auto: from the output's shape
  int threads = 1;                        // OpenCV's threads (process-wide); one per sweep worker

  void Validate() const;  // ConfigError naming the field; the model file is checked on load
};

// Where an image of width x height lands in the model's input: input = image * scale + pad.
struct InputTransform {
  double scale_x = 1.0, scale_y = 1.0;
  double pad_x = 0.0, pad_y = 0.0;  // left and top padding, input pixels
  int resized_width = 0, resized_height = 0;
  int pad_left = 0, pad_top = 0, pad_right = 0, pad_bottom = 0;  // border added after resizing
};
// Sizes in pixels; std::logic_error unless width, height and input_size are positive.
InputTransform InputTransformFor(int width, int height, int input_size, ResizeMode mode);

// A box in input pixels back to image pixels, clipped to [0, width] x [0, height].
Box ToImagePixels(const Box& input_box, const InputTransform& t, int width, int height);

// The decoded shape of a model's output.
struct OutputLayout {
  YoloLayout layout = YoloLayout::kV8;  // never kAuto
  int num_classes = 0;
  int num_anchors = 0;
  // An instance segmentation model's (YOLOv8-seg: [1, 4 + C + M, N] beside prototypes
  // [1, M, H, W]): the M mask coefficients after the class scores, which detection ignores.
  int mask_rows = 0;
};
// From the output's dimensions; throws std::invalid_argument saying why no layout fits.
OutputLayout OutputLayoutOf(const std::vector<int>& dims, YoloLayout wanted);

// The detections of one output tensor (row-major, as OutputLayoutOf described it), mapped to
// image pixels, before NMS.
// `data` must hold the whole tensor; its size is not checked.
std::vector<Detection> DecodeYoloOutput(const float* data, const OutputLayout& layout,
                                        const OnnxDetectorConfig& config, const InputTransform& t,
                                        int width, int height);

// Greedy NMS per class: by score (ties: the earlier detection first), a box is dropped when its
// IoU with a kept box of its class exceeds iou_thresh; at most max_keep survive, by score.
std::vector<Detection> NmsPerClass(std::vector<Detection> detections, double iou_thresh,
                                   int max_keep);

// "onnx:<file name of the model>", the detector's Name().
std::string OnnxDetectorLabel(const std::string& model_path);

class OnnxDetector final : public Detector {
 public:
  // Loads the model and runs it once on a blank input to learn its output layout. Throws
  // InputError naming the model file: unreadable, not ONNX, an op OpenCV cannot import, a
  // forward that fails at input_size, an output of no known layout, a kept class id the model
  // does not have. `config` must be valid.
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit OnnxDetector(const OnnxDetectorConfig& config);
  ~OnnxDetector() override;
  OnnxDetector(const OnnxDetector&) = delete;
  OnnxDetector& operator=(const OnnxDetector&) = delete;

  // Boxes by decreasing score, in image pixels; std::invalid_argument for an empty or non-RGB
  // frame.
  std::vector<Detection> Detect(const SensorFrame& frame) const override;
  std::string Name() const override;
  const OutputLayout& layout() const { return layout_; }
  const OnnxDetectorConfig& config() const { return config_; }

 private:
  struct Net;
  OnnxDetectorConfig config_;
  std::unique_ptr<Net> net_;
  OutputLayout layout_;
};

}  // namespace silbench::perception
