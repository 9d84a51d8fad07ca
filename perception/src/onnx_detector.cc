#include "silbench/perception/onnx_detector.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "onnx_net.h"
#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"

namespace silbench::perception {
namespace {

constexpr const char* kConvertHint =
    "; a stock Ultralytics YOLOv8/YOLO11 export must be converted first: /usr/bin/python3 "
    "tools/onnx_for_opencv.py IN.onnx OUT.onnx";

// Python's round() (half to even), which Ultralytics' letterbox arithmetic uses.
int PyRound(double v) { return static_cast<int>(std::nearbyint(v)); }

// OpenCV's exception text without its file/line prefix, on one line (the ONNX importer's is
// several lines, each quoted with "> ").
std::string Reason(const cv::Exception& e) {
  std::istringstream in(e.err.empty() ? e.what() : e.err);
  std::string line, out;
  while (std::getline(in, line)) {
    const std::size_t start = line.find_first_not_of("> \t");
    if (start == std::string::npos) continue;
    out += (out.empty() ? "" : " ") + line.substr(start);
  }
  return out;
}

// Silences OpenCV's own logging (the ONNX importer prints its errors to stderr before throwing;
// the InputError carries them instead).
class QuietOpenCv {
 public:
  QuietOpenCv() : saved_(cv::utils::logging::getLogLevel()) {
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  }
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(saved_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel saved_;
};

}  // namespace

namespace onnx_net {

bool Kept(const OnnxDetectorConfig& c, int class_id) {
  return c.classes.empty() ||
         std::find(c.classes.begin(), c.classes.end(), class_id) != c.classes.end();
}

Box CentreBox(double cx, double cy, double w, double h) {
  return {cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h};
}

std::string DimsText(const std::vector<int>& dims) {
  std::ostringstream os;
  os << "[";
  for (std::size_t i = 0; i < dims.size(); ++i) os << (i ? ", " : "") << dims[i];
  os << "]";
  return os.str();
}

std::vector<int> DimsOf(const cv::Mat& m) { return {m.size.p, m.size.p + m.dims}; }

InputError ModelError(const OnnxDetectorConfig& c, const std::string& why) {
  return InputError(c.model, "", 0, why);
}

LoadedNet Load(const OnnxDetectorConfig& c) {
  const std::string& path = c.model;
  const auto fail = [&](const std::string& why) { return ModelError(c, why); };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw fail("model file not found");
  if (!std::ifstream(path, std::ios::binary).good()) throw fail("model file cannot be read");
  cv::setNumThreads(c.threads);
  const QuietOpenCv quiet;
  LoadedNet n;
  try {
    n.net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw fail("OpenCV " CV_VERSION " cannot import this ONNX model: " + Reason(e) + kConvertHint);
  }
  if (n.net.empty()) throw fail("not an ONNX model OpenCV can read" + std::string(kConvertHint));
  n.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  n.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  n.outputs = n.net.getUnconnectedOutLayersNames();
  if (n.outputs.empty()) throw fail("the model has no output");
  // One forward on a blank input: proves the graph runs at input_size and shows the layout.
  const int s = c.input_size;
  const cv::Mat blank(std::vector<int>{1, 3, s, s}, CV_32F, cv::Scalar(114.0 / 255.0));
  try {
    n.net.setInput(blank);
    n.net.forward(n.blank_results, n.outputs);
  } catch (const cv::Exception& e) {
    throw fail("OpenCV " CV_VERSION " cannot run this model on a 1x3x" + std::to_string(s) + "x" +
               std::to_string(s) + " input (is input_size the model's imgsz?): " + Reason(e) +
               kConvertHint);
  }
  return n;
}

InputTransform SetInput(const ImageRgb8& im, const OnnxDetectorConfig& c, InputBuffers* b,
                        cv::dnn::Net* net) {
  if (im.empty() || im.channels != 3) throw std::invalid_argument("the model needs an RGB frame");
  const cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
  const int s = c.input_size;
  const InputTransform t = InputTransformFor(im.width, im.height, s, c.resize);
  // The letterbox: grey 114 everywhere once, the resized frame into its place every frame.
  const cv::Rect content(t.pad_left, t.pad_top, t.resized_width, t.resized_height);
  if (b->input.rows != s || b->input.cols != s || b->content != content) {
    b->input.create(s, s, CV_8UC3);
    b->input.setTo(cv::Scalar(114, 114, 114));
    b->content = content;
  }
  cv::Mat roi = b->input(content);
  if (content.width == im.width && content.height == im.height) {
    rgb.copyTo(roi);
  } else {
    cv::resize(rgb, roi, content.size(), 0.0, 0.0, cv::INTER_LINEAR);
  }
  cv::dnn::blobFromImage(b->input, b->blob, 1.0 / 255.0, cv::Size(), cv::Scalar(),
                         /*swapRB=*/false, /*crop=*/false, CV_32F);
  net->setInput(b->blob);
  return t;
}

}  // namespace onnx_net

using onnx_net::CentreBox;
using onnx_net::DimsText;
using onnx_net::Kept;

const char* YoloLayoutName(YoloLayout layout) {
  switch (layout) {
    case YoloLayout::kV8:
      return "v8";
    case YoloLayout::kV5:
      return "v5";
    case YoloLayout::kAuto:
      break;
  }
  return "auto";
}

const char* ResizeModeName(ResizeMode mode) {
  return mode == ResizeMode::kStretch ? "stretch" : "letterbox";
}

void OnnxDetectorConfig::Validate() const {
  check::InRange("input_size", input_size, 32, 4096);
  if (input_size % 32 != 0) {
    throw ConfigError("input_size",
                      "must be a multiple of 32 (YOLO strides), got " + std::to_string(input_size));
  }
  for (std::size_t i = 0; i < classes.size(); ++i) {
    check::InRange("classes[" + std::to_string(i) + "]", classes[i], 0, 9999);
  }
  check::InRange("conf_thresh", conf_thresh, 0.0, 1.0);
  check::InRange("nms_thresh", nms_thresh, 0.0, 1.0);
  check::InRange("max_detections", max_detections, 1, 100000);
  check::InRange("threads", threads, 1, 256);
}

InputTransform InputTransformFor(int width, int height, int input_size, ResizeMode mode) {
  SILBENCH_THROW_UNLESS(width > 0 && height > 0 && input_size > 0,
                        std::to_string(width) + "x" + std::to_string(height));
  InputTransform t;
  const double s = input_size;
  if (mode == ResizeMode::kStretch) {
    t.scale_x = s / width;
    t.scale_y = s / height;
    t.resized_width = t.resized_height = input_size;
    return t;
  }
  // Ultralytics' LetterBox (auto=False, scaleup=True, center=True) and scale_boxes.
  const double gain = std::min(s / height, s / width);
  t.scale_x = t.scale_y = gain;
  t.resized_width = PyRound(width * gain);
  t.resized_height = PyRound(height * gain);
  const double dw = 0.5 * (input_size - t.resized_width);
  const double dh = 0.5 * (input_size - t.resized_height);
  t.pad_left = PyRound(dw - 0.1);
  t.pad_right = PyRound(dw + 0.1);
  t.pad_top = PyRound(dh - 0.1);
  t.pad_bottom = PyRound(dh + 0.1);
  t.pad_x = PyRound(0.5 * (s - width * gain) - 0.1);
  t.pad_y = PyRound(0.5 * (s - height * gain) - 0.1);
  return t;
}

Box ToImagePixels(const Box& b, const InputTransform& t, int width, int height) {
  const auto x = [&](double v) { return std::clamp((v - t.pad_x) / t.scale_x, 0.0, 1.0 * width); };
  const auto y = [&](double v) { return std::clamp((v - t.pad_y) / t.scale_y, 0.0, 1.0 * height); };
  return {x(b.x0), y(b.y0), x(b.x1), y(b.y1)};
}

OutputLayout OutputLayoutOf(const std::vector<int>& dims, YoloLayout wanted) {
  const auto unknown = [&](const std::string& why) {
    return std::invalid_argument("output shape " + DimsText(dims) + " is no known layout: " + why);
  };
  if (dims.size() != 3 || dims[0] != 1) {
    throw unknown("expected [1, 4 + C, N] (YOLOv8/YOLO11) or [1, N, 5 + C] (YOLOv5), batch 1");
  }
  const int a = dims[1], b = dims[2];
  YoloLayout layout = wanted;
  if (layout == YoloLayout::kAuto) {
    if (a == b) {
      throw unknown("ambiguous, set layout to v8 ([1, 4 + C, N]) or v5 ([1, N, 5 + C])");
    }
    layout = a < b ? YoloLayout::kV8 : YoloLayout::kV5;
  }
  OutputLayout out;
  out.layout = layout;
  if (layout == YoloLayout::kV8) {
    if (a < 5 || b < 1) {
      throw unknown("not [1, 4 + C, N] with C >= 1 (layout v8)");
    }
    out.num_classes = a - 4;
    out.num_anchors = b;
  } else {
    if (b < 6 || a < 1) {
      throw unknown("not [1, N, 5 + C] with C >= 1 (layout v5)");
    }
    out.num_classes = b - 5;
    out.num_anchors = a;
  }
  return out;
}

std::vector<Detection> DecodeYoloOutput(const float* data, const OutputLayout& layout,
                                        const OnnxDetectorConfig& config, const InputTransform& t,
                                        int width, int height) {
  const int n = layout.num_anchors;
  const int nc = layout.num_classes;
  const bool v8 = layout.layout == YoloLayout::kV8;
  // Element r of anchor j.
  const auto at = [&](int j, int r) -> double {
    return v8 ? data[static_cast<std::size_t>(r) * n + j]
              : data[static_cast<std::size_t>(j) * (5 + nc + layout.mask_rows) + r];
  };
  const int first_class = v8 ? 4 : 5;
  std::vector<Detection> out;
  for (int j = 0; j < n; ++j) {
    const double objectness = v8 ? 1.0 : at(j, 4);
    if (objectness <= config.conf_thresh) continue;
    int best = 0;
    double best_score = at(j, first_class);
    for (int c = 1; c < nc; ++c) {
      const double s = at(j, first_class + c);
      if (s > best_score) best_score = s, best = c;
    }
    const double score = objectness * best_score;
    if (!(score > config.conf_thresh) || !Kept(config, best)) continue;
    Detection d;
    d.box = ToImagePixels(CentreBox(at(j, 0), at(j, 1), at(j, 2), at(j, 3)), t, width, height);
    if (d.box.area() <= 0.0) continue;
    d.score = std::min(1.0, score);
    d.class_id = best;
    out.push_back(d);
  }
  return out;
}

std::vector<Detection> NmsPerClass(std::vector<Detection> detections, double iou_thresh,
                                   int max_keep) {
  std::vector<std::size_t> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return detections[a].score > detections[b].score;
  });
  std::vector<Detection> kept;
  for (const std::size_t i : order) {
    if (static_cast<int>(kept.size()) >= max_keep) break;
    const Detection& d = detections[i];
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return k.class_id == d.class_id && IoU(k.box, d.box) > iou_thresh;
    });
    if (!suppressed) kept.push_back(d);
  }
  return kept;
}

struct OnnxDetector::Net {
  cv::dnn::Net net;
  std::string output_name;
  onnx_net::InputBuffers buffers;
};

OnnxDetector::OnnxDetector(const OnnxDetectorConfig& config)
    : config_(RequireValid(config, "OnnxDetectorConfig")), net_(std::make_unique<Net>()) {
  onnx_net::LoadedNet loaded = onnx_net::Load(config_);
  net_->net = loaded.net;
  const auto fail = [&](const std::string& why) { return onnx_net::ModelError(config_, why); };
  // The first output of a known layout (Ultralytics and YOLOv5 exports have one).
  std::string why;
  for (std::size_t i = 0; i < loaded.blank_results.size() && net_->output_name.empty(); ++i) {
    try {
      layout_ = OutputLayoutOf(onnx_net::DimsOf(loaded.blank_results[i]), config_.layout);
      net_->output_name = loaded.outputs[i];
    } catch (const std::invalid_argument& e) {
      why += (why.empty() ? "" : "; ") + loaded.outputs[i] + ": " + e.what();
    }
  }
  if (net_->output_name.empty()) throw fail(why);
  // Prototypes beside the detections: an instance segmentation model, whose mask coefficients
  // follow the class scores.
  for (const cv::Mat& m : loaded.blank_results) {
    const std::vector<int> p = onnx_net::DimsOf(m);
    if (p.size() != 4 || p[0] != 1) continue;
    if (layout_.num_classes <= p[1]) {
      throw fail("its prototypes " + onnx_net::DimsText(p) + " ask for " + std::to_string(p[1]) +
                 " mask coefficients, more than the detections' rows after the box leave (" +
                 std::to_string(layout_.num_classes) + ")");
    }
    layout_.mask_rows = p[1];
    layout_.num_classes -= p[1];
    break;
  }
  for (std::size_t i = 0; i < config_.classes.size(); ++i) {
    if (config_.classes[i] >= layout_.num_classes) {
      throw fail("class id " + std::to_string(config_.classes[i]) +
                 " (perception.detector.classes[" + std::to_string(i) +
                 "]) is beyond the model's " + std::to_string(layout_.num_classes) +
                 " class(es): allowed 0.." + std::to_string(layout_.num_classes - 1));
    }
  }
}

OnnxDetector::~OnnxDetector() = default;

std::string OnnxDetectorLabel(const std::string& model_path) {
  return "onnx:" + std::filesystem::path(model_path).filename().string();
}

std::string OnnxDetector::Name() const { return OnnxDetectorLabel(config_.model); }

std::vector<Detection> OnnxDetector::Detect(const SensorFrame& frame) const {
  const ImageRgb8& im = frame.rgb;
  if (im.empty() || im.channels != 3) throw std::invalid_argument("Detect needs an RGB frame");
  const InputTransform t = onnx_net::SetInput(im, config_, &net_->buffers, &net_->net);
  cv::Mat out = net_->net.forward(net_->output_name);
  if (!out.isContinuous()) out = out.clone();
  return NmsPerClass(DecodeYoloOutput(out.ptr<float>(), layout_, config_, t, im.width, im.height),
                     config_.nms_thresh, config_.max_detections);
}

}  // namespace silbench::perception
