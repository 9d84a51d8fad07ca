#include "silbench/perception/onnx_segmenter.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "onnx_net.h"
#include "silbench/core/config_error.h"

namespace silbench::perception {

void OnnxSegmenterConfig::Validate() const {
  net.Validate();
  if (!(mask_threshold > 0.0 && mask_threshold < 1.0)) {
    throw ConfigError("mask_threshold", "must be in (0, 1), got " + std::to_string(mask_threshold));
  }
}

struct OnnxSegmenter::Net {
  cv::dnn::Net net;
  std::vector<std::string> outputs;  // detections, prototypes
  onnx_net::InputBuffers buffers;
};

OnnxSegmenter::OnnxSegmenter(const OnnxSegmenterConfig& config)
    : config_(RequireValid(config, "OnnxSegmenterConfig")), net_(std::make_unique<Net>()) {
  onnx_net::LoadedNet loaded = onnx_net::Load(config_.net);
  net_->net = loaded.net;
  const auto fail = [&](const std::string& why) { return onnx_net::ModelError(config_.net, why); };
  std::string seen;
  int det = -1, protos = -1;
  for (std::size_t i = 0; i < loaded.blank_results.size(); ++i) {
    const std::vector<int> dims = onnx_net::DimsOf(loaded.blank_results[i]);
    seen += (seen.empty() ? "" : ", ") + loaded.outputs[i] + " " + onnx_net::DimsText(dims);
    if (dims.size() == 4 && dims[0] == 1 && protos < 0) protos = static_cast<int>(i);
    if (dims.size() == 3 && dims[0] == 1 && det < 0) det = static_cast<int>(i);
  }
  if (protos < 0 || det < 0) {
    throw fail(
        "not an instance segmentation model of the YOLOv8-seg layout (detections [1, 4 + "
        "C + M, N] and prototypes [1, M, H, W]); its outputs: " +
        seen);
  }
  const std::vector<int> p = onnx_net::DimsOf(loaded.blank_results[protos]);
  const std::vector<int> d = onnx_net::DimsOf(loaded.blank_results[det]);
  num_masks_ = p[1];
  num_classes_ = d[1] - 4 - num_masks_;
  if (num_masks_ < 1 || num_classes_ < 1) {
    throw fail("detections " + onnx_net::DimsText(d) +
               " do not hold 4 box rows, at least one "
               "class and the " +
               std::to_string(num_masks_) +
               " mask coefficients of the "
               "prototypes " +
               onnx_net::DimsText(p));
  }
  for (std::size_t i = 0; i < config_.net.classes.size(); ++i) {
    if (config_.net.classes[i] >= num_classes_) {
      throw fail("class id " + std::to_string(config_.net.classes[i]) + " (classes[" +
                 std::to_string(i) + "]) is beyond the model's " + std::to_string(num_classes_) +
                 " class(es): allowed 0.." + std::to_string(num_classes_ - 1));
    }
  }
  net_->outputs = {loaded.outputs[static_cast<std::size_t>(det)],
                   loaded.outputs[static_cast<std::size_t>(protos)]};
}

OnnxSegmenter::~OnnxSegmenter() = default;

namespace {

// The instance of `mask` (255 inside), `origin` its top-left pixel in an image `width` wide:
// pixels in row-major order, their box, the inscribed disc (the distance map's maximum).
FruitInstance InstanceOf(const cv::Mat& mask, const cv::Point& origin, int width) {
  FruitInstance f;
  int x0 = mask.cols, y0 = mask.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      f.pixels.push_back((y + origin.y) * width + x + origin.x);
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  if (f.pixels.empty()) return f;
  f.box = {x0 + origin.x, y0 + origin.y, x1 - x0 + 1, y1 - y0 + 1};
  cv::Mat padded, dist;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double best = 0.0;
  cv::Point at;
  cv::minMaxLoc(dist, nullptr, &best, nullptr, &at);
  f.radius_px = best;
  f.centre = Eigen::Vector2d(at.x - 1 + origin.x, at.y - 1 + origin.y);
  return f;
}

}  // namespace

std::vector<SegmentedInstance> OnnxSegmenter::Segment(const ImageRgb8& rgb) const {
  const OnnxDetectorConfig& c = config_.net;
  const InputTransform t = onnx_net::SetInput(rgb, c, &net_->buffers, &net_->net);
  std::vector<cv::Mat> out;
  net_->net.forward(out, net_->outputs);
  cv::Mat det = out[0].isContinuous() ? out[0] : out[0].clone();
  cv::Mat protos = out[1].isContinuous() ? out[1] : out[1].clone();
  const int n = det.size[2], nc = num_classes_, nm = num_masks_;
  const int ph = protos.size[2], pw = protos.size[3];
  const float* d = det.ptr<float>();
  const float* p = protos.ptr<float>();
  const auto at = [&](int j, int r) { return d[static_cast<std::size_t>(r) * n + j]; };

  // Candidates as OnnxDetector decodes them; each remembers its anchor for the coefficients.
  std::vector<Detection> candidates;
  std::vector<int> anchor;
  for (int j = 0; j < n; ++j) {
    int best = 0;
    double score = at(j, 4);
    for (int k = 1; k < nc; ++k)
      if (at(j, 4 + k) > score) score = at(j, 4 + k), best = k;
    if (!(score > c.conf_thresh) || !onnx_net::Kept(c, best)) continue;
    Detection x;
    x.box = ToImagePixels(onnx_net::CentreBox(at(j, 0), at(j, 1), at(j, 2), at(j, 3)), t, rgb.width,
                          rgb.height);
    if (x.box.area() <= 0.0) continue;
    x.score = std::min(1.0, score);
    x.class_id = best;
    candidates.push_back(x);
    anchor.push_back(j);
  }
  const std::vector<Detection> kept = NmsPerClass(candidates, c.nms_thresh, c.max_detections);

  std::vector<SegmentedInstance> instances;
  const double sx = static_cast<double>(pw) / c.input_size;
  const double sy = static_cast<double>(ph) / c.input_size;
  std::vector<float> sigmoid(static_cast<std::size_t>(ph) * pw);
  for (const Detection& k : kept) {
    // NMS copies the detections it keeps: the first candidate equal to k is its anchor.
    std::size_t i = 0;
    while (i < candidates.size() &&
           !(candidates[i].box.x0 == k.box.x0 && candidates[i].box.y0 == k.box.y0 &&
             candidates[i].box.x1 == k.box.x1 && candidates[i].box.y1 == k.box.y1 &&
             candidates[i].score == k.score && candidates[i].class_id == k.class_id))
      ++i;
    const int j = anchor[i];
    // Each image pixel of the box: its centre in the input, then on the prototypes' grid.
    const int bx0 = std::max(0, static_cast<int>(std::floor(k.box.x0)));
    const int by0 = std::max(0, static_cast<int>(std::floor(k.box.y0)));
    const int bx1 = std::min(rgb.width, static_cast<int>(std::ceil(k.box.x1)));
    const int by1 = std::min(rgb.height, static_cast<int>(std::ceil(k.box.y1)));
    if (bx1 <= bx0 || by1 <= by0) continue;
    // The mask on the prototypes' grid, only where the box's pixels sample it (a cell around
    // each corner's sample, clamped to the grid).
    const auto grid = [](double v, int n) {
      return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1);
    };
    const int gu0 = grid((bx0 + 0.5) * t.scale_x * sx + t.pad_x * sx - 0.5, pw);
    const int gv0 = grid((by0 + 0.5) * t.scale_y * sy + t.pad_y * sy - 0.5, ph);
    const int gu1 =
        std::min(pw - 1, grid((bx1 - 0.5) * t.scale_x * sx + t.pad_x * sx - 0.5, pw) + 2);
    const int gv1 =
        std::min(ph - 1, grid((by1 - 0.5) * t.scale_y * sy + t.pad_y * sy - 0.5, ph) + 2);
    for (int y = std::max(0, gv0 - 1); y <= gv1; ++y)
      for (int x = std::max(0, gu0 - 1); x <= gu1; ++x) {
        double v = 0.0;
        for (int m = 0; m < nm; ++m) {
          v += at(j, 4 + nc + m) * p[(static_cast<std::size_t>(m) * ph + y) * pw + x];
        }
        sigmoid[static_cast<std::size_t>(y) * pw + x] =
            static_cast<float>(1.0 / (1.0 + std::exp(-v)));
      }
    cv::Mat mask(by1 - by0, bx1 - bx0, CV_8UC1, cv::Scalar(0));
    for (int y = by0; y < by1; ++y)
      for (int x = bx0; x < bx1; ++x) {
        const double u = ((x + 0.5) * t.scale_x + t.pad_x) * sx - 0.5;
        const double v = ((y + 0.5) * t.scale_y + t.pad_y) * sy - 0.5;
        const double gu = std::clamp(u, 0.0, pw - 1.0), gv = std::clamp(v, 0.0, ph - 1.0);
        const int u0 = std::min(static_cast<int>(gu), pw - 2 < 0 ? 0 : pw - 2);
        const int v0 = std::min(static_cast<int>(gv), ph - 2 < 0 ? 0 : ph - 2);
        const int u1 = std::min(u0 + 1, pw - 1), v1 = std::min(v0 + 1, ph - 1);
        const double fu = gu - u0, fv = gv - v0;
        const auto s = [&](int xx, int yy) {
          return static_cast<double>(sigmoid[static_cast<std::size_t>(yy) * pw + xx]);
        };
        const double value = (1 - fv) * ((1 - fu) * s(u0, v0) + fu * s(u1, v0)) +
                             fv * ((1 - fu) * s(u0, v1) + fu * s(u1, v1));
        if (value >= config_.mask_threshold) mask.at<std::uint8_t>(y - by0, x - bx0) = 255;
      }
    SegmentedInstance s;
    s.detection = k;
    s.mask = InstanceOf(mask, cv::Point(bx0, by0), rgb.width);
    if (!s.mask.pixels.empty()) instances.push_back(std::move(s));
  }
  return instances;
}

}  // namespace silbench::perception
