#include "silbench/perception/detector_error_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "silbench/core/config_error.h"
#include "silbench/core/random.h"

namespace silbench::perception {
namespace {

// A portable stream of uniform and normal draws (std::*_distribution are not portable).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : state_(seed) {}
  double Uniform() {  // [0, 1)
    state_ += 0x9e3779b97f4a7c15ull;
    return static_cast<double>(Mix64(state_) >> 11) * 0x1.0p-53;
  }
  double Normal() {  // Box-Muller
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  int Poisson(double mean) {  // Knuth; means here are small
    const double limit = std::exp(-mean);
    int k = 0;
    for (double p = Uniform(); p > limit && k < 1000; p *= Uniform()) ++k;
    return k;
  }

 private:
  std::uint64_t state_;
};

}  // namespace

void DetectorErrorModelConfig::Validate() const {
  check::InRange("bias_x0", bias_x0, -0.5, 0.5);
  check::InRange("bias_x1", bias_x1, -0.5, 0.5);
  check::InRange("bias_y0", bias_y0, -0.5, 0.5);
  check::InRange("bias_y1", bias_y1, -0.5, 0.5);
  check::InRange("bias_x", bias_x, -0.5, 1.0);
  check::InRange("bias_px", bias_px, -30.0, 30.0);
  check::InRange("blur_bias_x", blur_bias_x, -0.2, 0.2);
  check::InRange("noise_x", noise_x, 0.0, 0.5);
  check::InRange("noise_y", noise_y, 0.0, 0.5);
  check::InRange("noise_px", noise_px, 0.0, 50.0);
  check::InRange("score", score, 0.0, 1.0);
  check::InRange("score_per_blur_px", score_per_blur_px, 0.0, 1.0);
  check::InRange("score_noise", score_noise, 0.0, 0.5);
  check::InRange("score_drift", score_drift, 0.0, 0.5);
  check::InRange("score_drift_s", score_drift_s, 0.01, 10.0);
  check::InRange("miss", miss, 0.0, 1.0);
  check::InRange("miss_per_blur_px", miss_per_blur_px, 0.0, 1.0);
  check::InRange("miss_at_border", miss_at_border, 0.0, 1.0);
  check::InRange("false_positives", false_positives, 0.0, 20.0);
  check::InRange("false_positive_min_px", false_positive_min_px, 1.0, 4096.0);
  check::InRange("false_positive_max_px", false_positive_max_px, false_positive_min_px, 4096.0);
  check::InRange("false_positive_min_score", false_positive_min_score, 0.0, 1.0);
  check::InRange("false_positive_max_score", false_positive_max_score, false_positive_min_score,
                 1.0);
}

double ScoreDrift(std::uint64_t seed, double t_s, double period_s) {
  const double u = t_s / period_s;
  const double k0 = std::floor(u);
  const auto knot = [&](double k) {
    return Draws(StreamSeed(seed, 0x64726966 /* "drif" */,
                            static_cast<std::uint64_t>(static_cast<std::int64_t>(k))))
        .Normal();
  };
  const double f = u - k0;
  const double w = f * f * (3.0 - 2.0 * f);  // smoothstep
  const double a = 1.0 - w;
  return (a * knot(k0) + w * knot(k0 + 1.0)) / std::sqrt(a * a + w * w);
}

double BlurLengthPx(const SensorFrame& frame, const Box& box) {
  const DepthImage& d = frame.depth;
  if (frame.exposure_s <= 0.0 || d.data.empty()) return 0.0;
  std::vector<float> z;
  for (int j = 1; j <= 3; ++j) {
    for (int i = 1; i <= 3; ++i) {
      const int x = static_cast<int>(box.x0 + box.width() * (1.0 + i) / 5.0);
      const int y = static_cast<int>(box.y0 + box.height() * (1.0 + j) / 5.0);
      if (x < 0 || y < 0 || x >= d.width || y >= d.height) continue;
      if (d.at(x, y) > 0.0f) z.push_back(d.at(x, y));
    }
  }
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  const double median = z[z.size() / 2];
  return std::abs(frame.belt_speed_encoder_mps) * frame.exposure_s * frame.camera.intrinsics.fx /
         median;
}

DetectedFrame DescribeDetections(const SensorFrame& frame, std::vector<Detection> detections) {
  DetectedFrame d;
  d.index = frame.index;
  d.t_capture = frame.t_capture;
  d.width = frame.rgb.width;
  d.height = frame.rgb.height;
  d.blur_px.reserve(detections.size());
  for (const Detection& det : detections) d.blur_px.push_back(BlurLengthPx(frame, det.box));
  d.detections = std::move(detections);
  return d;
}

std::vector<Detection> ApplyDetectorErrors(const DetectorErrorModelConfig& c, std::uint64_t seed,
                                           const SensorFrame& frame,
                                           std::vector<Detection> detections) {
  RequireValid(c, "DetectorErrorModelConfig");
  if (!c.enabled) return detections;
  return ApplyDetectorErrors(c, seed, DescribeDetections(frame, std::move(detections)));
}

std::vector<Detection> ApplyDetectorErrors(const DetectorErrorModelConfig& c, std::uint64_t seed,
                                           const DetectedFrame& frame) {
  RequireValid(c, "DetectorErrorModelConfig");
  if (!c.enabled) return frame.detections;
  Draws draw(StreamSeed(seed, 0x64657465 /* "dete" */, static_cast<std::uint64_t>(frame.index)));
  const double w_img = frame.width, h_img = frame.height;
  const double drift =
      c.score_drift > 0.0
          ? c.score_drift * ScoreDrift(seed, SimTimeToSeconds(frame.t_capture), c.score_drift_s)
          : 0.0;
  std::vector<Detection> out;
  for (std::size_t k = 0; k < frame.detections.size(); ++k) {
    const Detection& d = frame.detections[k];
    const Box& b = d.box;
    const bool border = b.x0 <= 0.5 || b.y0 <= 0.5 || b.x1 >= w_img - 0.5 || b.y1 >= h_img - 0.5;
    const double blur = frame.blur_px.at(k);
    const double p_miss = std::clamp(
        c.miss + c.miss_per_blur_px * blur + (border ? c.miss_at_border : 0.0), 0.0, 1.0);
    const double bias_x = c.bias_x + c.blur_bias_x * blur;
    const double u_miss = draw.Uniform();
    const double w = b.width(), h = b.height();
    const double n[5] = {draw.Normal(), draw.Normal(), draw.Normal(), draw.Normal(), draw.Normal()};
    if (u_miss < p_miss) continue;
    const double sx = c.noise_x * w + c.noise_px, sy = c.noise_y * h + c.noise_px;
    Detection e = d;
    e.box.x0 = std::clamp(b.x0 - (c.bias_x0 + bias_x) * w - c.bias_px + sx * n[0], 0.0, w_img);
    e.box.x1 = std::clamp(b.x1 + (c.bias_x1 + bias_x) * w + c.bias_px + sx * n[1], 0.0, w_img);
    const double score = c.score > 0.0 ? c.score : d.score;
    e.score =
        std::clamp(score - c.score_per_blur_px * blur + c.score_noise * n[4] + drift, 0.0, 1.0);
    e.box.y0 = std::clamp(b.y0 - c.bias_y0 * h + sy * n[2], 0.0, h_img);
    e.box.y1 = std::clamp(b.y1 + c.bias_y1 * h + sy * n[3], 0.0, h_img);
    if (e.box.x1 - e.box.x0 < 1.0 || e.box.y1 - e.box.y0 < 1.0) continue;  // collapsed
    out.push_back(e);
  }
  const int false_boxes = draw.Poisson(c.false_positives);
  for (int i = 0; i < false_boxes; ++i) {
    const double span = c.false_positive_max_px - c.false_positive_min_px;
    const double bw = c.false_positive_min_px + span * draw.Uniform();
    const double bh = c.false_positive_min_px + span * draw.Uniform();
    Detection f;
    f.box.x0 = draw.Uniform() * std::max(0.0, w_img - bw);
    f.box.y0 = draw.Uniform() * std::max(0.0, h_img - bh);
    f.box.x1 = std::min(w_img, f.box.x0 + bw);
    f.box.y1 = std::min(h_img, f.box.y0 + bh);
    f.score = c.false_positive_min_score +
              (c.false_positive_max_score - c.false_positive_min_score) * draw.Uniform();
    out.push_back(f);
  }
  return out;
}

}  // namespace silbench::perception
