#include "silbench/sim/render/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/core/random.h"

namespace silbench::sim::render {
namespace {

constexpr int kTableBits = 16;
constexpr std::size_t kTableSize = std::size_t{1} << kTableBits;

// Inverse of the standard normal CDF by Newton's method on 0.5 * erfc(-x / sqrt(2)).
double NormalQuantile(double p) {
  double x = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.14159265358979323846);
    const double step = (cdf - p) / std::max(pdf, 1e-300);
    x -= std::clamp(step, -1.0, 1.0);
    if (std::abs(step) < 1e-12) break;
  }
  return x;
}

// Four 16-bit table indices per 64-bit hash.
class GaussianStream {
 public:
  explicit GaussianStream(std::uint64_t seed) : seed_(seed), table_(GaussianTable()) {}
  float operator()(std::size_t i) const {
    const std::uint64_t h = Mix64(seed_ + (i >> 2));
    const auto idx = static_cast<std::size_t>((h >> ((i & 3u) * 16u)) & 0xFFFFu);
    return table_[idx];
  }

 private:
  std::uint64_t seed_;
  const float* table_;
};

}  // namespace

const float* GaussianTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kTableSize);
    for (std::size_t k = 0; k < kTableSize; ++k) {
      t[k] = static_cast<float>(NormalQuantile((static_cast<double>(k) + 0.5) / kTableSize));
    }
    return t;
  }();
  return table.data();
}

double DepthFocalPx(const DepthNoiseConfig& config, int width) {
  return 0.5 * width / std::tan(0.5 * config.hfov_deg * 3.14159265358979323846 / 180.0);
}

void ApplyDepthNoise(const DepthNoiseConfig& config, std::uint64_t frame_seed, DepthImage* depth) {
  const int w = depth->width;
  const int h = depth->height;
  std::vector<float>& z = depth->data;
  if (config.enabled && config.edge_jump > 0.0) {
    // Invalidate the far pixel of every neighbour pair across a depth jump.
    std::vector<std::uint8_t> invalid(z.size(), 0);
    const auto jump = static_cast<float>(config.edge_jump);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = depth->Index(x, y);
        if (x + 1 < w) {
          const std::size_t j = i + 1;
          if (std::abs(z[i] - z[j]) > jump) invalid[z[i] > z[j] ? i : j] = 1;
        }
        if (y + 1 < h) {
          const std::size_t j = i + static_cast<std::size_t>(w);
          if (std::abs(z[i] - z[j]) > jump) invalid[z[i] > z[j] ? i : j] = 1;
        }
      }
    }
    for (std::size_t i = 0; i < z.size(); ++i) {
      if (invalid[i]) z[i] = 0.0f;
    }
  }
  const double k = config.subpixel / (DepthFocalPx(config, w) * config.baseline);
  const GaussianStream gauss(frame_seed);
  const double q = config.quantization;
  for (std::size_t i = 0; i < z.size(); ++i) {
    double v = z[i];
    if (v <= 0.0) continue;
    if (config.enabled) {
      v += v * v * k * static_cast<double>(gauss(i));
      if (q > 0.0) v = std::round(v / q) * q;
    }
    z[i] = (v < config.min_range || v > config.max_range) ? 0.0f : static_cast<float>(v);
  }
}

void ApplyRgbNoise(double std_dn, std::uint64_t frame_seed, ImageRgb8* rgb) {
  if (std_dn <= 0.0) return;
  const GaussianStream gauss(frame_seed);
  const auto s = static_cast<float>(std_dn);
  for (std::size_t i = 0; i < rgb->data.size(); ++i) {
    const float v = static_cast<float>(rgb->data[i]) + s * gauss(i);
    rgb->data[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
}

}  // namespace silbench::sim::render
