#include "silbench/sim/render/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "silbench/core/config_error.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"

namespace silbench::sim::render {

void DepthNoiseConfig::Validate() const {
  check::Positive("baseline", baseline, 1.0);
  check::InRange("hfov_deg", hfov_deg, 10.0, 150.0);
  check::InRange("subpixel", subpixel, 0.0, 2.0);
  check::InRange("quantization", quantization, 0.0, 0.1);
  check::InRange("min_range", min_range, 0.0, 100.0);
  check::InRange("max_range", max_range, min_range, 65.0);
  check::InRange("edge_jump", edge_jump, 0.0, 10.0);
  check::InRange("window_px", window_px, 1, 31);
  check::InRange("flying_fraction", flying_fraction, 0.0, 1.0);
  check::InRange("dark_level", dark_level, 0, 255);
  check::InRange("saturated_level", saturated_level, 1, 256);
}

namespace {

// 4096 quantiles (16 KiB, cache-resident); finer than the 1 mm and 1 DN quantisation applied
// after the noise. Five 12-bit indices per 64-bit hash.
constexpr int kTableBits = 12;
constexpr std::size_t kTableSize = std::size_t{1} << kTableBits;

// Inverse of the standard normal CDF by Newton's method on 0.5 * erfc(-x / sqrt(2)).
double NormalQuantile(double p) {
  double x = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi);
    const double step = (cdf - p) / std::max(pdf, 1e-300);
    x -= std::clamp(step, -1.0, 1.0);
    if (std::abs(step) < 1e-12) break;
  }
  return x;
}

// Standard normal draws for a run of samples: four 16-bit table indices per 64-bit hash of
// (seed, i / 4), so sample i is the same whatever order the samples are drawn in.
// Table indices for a run of samples: fn(i, k) with k the table index of sample i.
template <typename Fn>
void ForEachTableIndex(std::uint64_t seed, std::size_t n, Fn&& fn) {
  constexpr std::uint64_t kMask = kTableSize - 1;
  std::size_t i = 0;
  for (std::uint64_t block = 0; i + 5 <= n; ++block, i += 5) {
    const std::uint64_t h = Mix64(seed + block);
    fn(i, h & kMask);
    fn(i + 1, (h >> 12) & kMask);
    fn(i + 2, (h >> 24) & kMask);
    fn(i + 3, (h >> 36) & kMask);
    fn(i + 4, (h >> 48) & kMask);
  }
  std::uint64_t h = Mix64(seed + i / 5);
  for (; i < n; ++i, h >>= 12) fn(i, h & kMask);
}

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
  return 0.5 * width / std::tan(0.5 * config.hfov_deg * kPi / 180.0);
}

void ApplyDepthNoise(const DepthNoiseConfig& config, const float* gaussian, DepthImage* depth) {
  const int w = depth->width;
  const int h = depth->height;
  float* z = depth->data.data();
  const std::size_t n = depth->data.size();
  if (config.enabled && config.edge_jump > 0.0) {
    // Invalidate the far pixel of every neighbour pair across a depth jump (stereo shadow).
    // Row y is cleared only after its comparisons with rows y - 1 and y + 1 used its values.
    const auto W = static_cast<std::size_t>(w);
    const auto jump = static_cast<float>(config.edge_jump);
    std::vector<std::uint8_t> cur(W, 0);
    std::vector<std::uint8_t> below(W, 0);
    // Branch-free passes (each writes one flag array) so that they vectorise.
    for (int y = 0; y < h; ++y) {
      float* r = z + static_cast<std::size_t>(y) * W;
      for (std::size_t x = 0; x + 1 < W; ++x) {
        cur[x] |= static_cast<std::uint8_t>(r[x] - r[x + 1] > jump);
      }
      for (std::size_t x = 0; x + 1 < W; ++x) {
        cur[x + 1] |= static_cast<std::uint8_t>(r[x + 1] - r[x] > jump);
      }
      if (y + 1 < h) {
        const float* d = r + W;
        for (std::size_t x = 0; x < W; ++x) {
          cur[x] |= static_cast<std::uint8_t>(r[x] - d[x] > jump);
          below[x] |= static_cast<std::uint8_t>(d[x] - r[x] > jump);
        }
      }
      for (std::size_t x = 0; x < W; ++x) r[x] = cur[x] ? 0.0f : r[x];
      std::swap(cur, below);
      std::fill(below.begin(), below.end(), 0);
    }
  }
  const auto lo = static_cast<float>(config.min_range);
  const auto hi = static_cast<float>(config.max_range);
  if (!config.enabled) {
    for (std::size_t i = 0; i < n; ++i) z[i] = ((z[i] < lo) | (z[i] > hi)) ? 0.0f : z[i];
    return;
  }
  const auto k = static_cast<float>(config.subpixel / (DepthFocalPx(config, w) * config.baseline));
  const auto q = static_cast<float>(config.quantization);
  // Branch-free so that it vectorises: invalid (0) pixels stay 0, the rest get noise, then
  // quantisation by truncating v / q + 0.5 (v > 0; v / q < 2^31 for any valid range).
  if (q > 0.0f) {
    const float inv_q = 1.0f / q;
    for (std::size_t i = 0; i < n; ++i) {
      const float v = z[i];
      const float noisy = v + v * v * k * gaussian[i];
      const float quantised =
          q * static_cast<float>(static_cast<std::int32_t>(noisy * inv_q + 0.5f));
      const bool keep = (v > 0.0f) & (quantised >= lo) & (quantised <= hi);
      z[i] = keep ? quantised : 0.0f;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const float v = z[i];
      const float noisy = v + v * v * k * gaussian[i];
      const bool keep = (v > 0.0f) & (noisy >= lo) & (noisy <= hi);
      z[i] = keep ? noisy : 0.0f;
    }
  }
}

void ApplyRgbNoise(const std::int8_t* dn, ImageRgb8* rgb) {
  std::uint8_t* p = rgb->data.data();
  const std::size_t n = rgb->data.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int v = static_cast<int>(p[i]) + dn[i];
    p[i] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
  }
}

NoiseBank::NoiseBank(std::uint64_t run_seed, std::size_t size, double rgb_std_dn, bool q12)
    : gaussian_(size), dn_(size), q12_(q12 ? size : 0) {
  const float* table = GaussianTable();
  // Each draw is one of the table's values: its DN and fixed-point forms are looked up, not
  // rounded per draw (the same values, a bank of millions built in a fraction of the time).
  std::vector<std::int8_t> dn_of(kTableSize);
  std::vector<std::int16_t> q12_of(kTableSize);
  for (std::size_t k = 0; k < kTableSize; ++k) {
    // round(v + s g) = v + round(s g) for integer v: the RGB noise is kept in whole DN.
    dn_of[k] =
        static_cast<std::int8_t>(std::clamp(std::lround(rgb_std_dn * table[k]), -127L, 127L));
    q12_of[k] = static_cast<std::int16_t>(std::lround(4096.0 * table[k]));  // |z| < 5
  }
  ForEachTableIndex(run_seed, size, [&](std::size_t i, std::uint64_t idx) {
    gaussian_[i] = table[idx];
    dn_[i] = dn_of[idx];
    if (q12) q12_[i] = q12_of[idx];
  });
}

std::size_t NoiseBank::Offset(std::uint64_t frame_seed, std::size_t n) const {
  if (n * 2 > gaussian_.size())
    throw std::logic_error("NoiseBank window larger than half the bank");
  return static_cast<std::size_t>(Mix64(frame_seed) % (gaussian_.size() - n + 1));
}

const float* NoiseBank::Gaussian(std::uint64_t frame_seed, std::size_t n) const {
  return gaussian_.data() + Offset(frame_seed, n);
}

const std::int16_t* NoiseBank::GaussianQ12(std::uint64_t frame_seed, std::size_t n) const {
  if (q12_.empty()) throw std::logic_error("NoiseBank built without fixed-point draws");
  return q12_.data() + Offset(frame_seed, n);
}

const std::int8_t* NoiseBank::RgbDn(std::uint64_t frame_seed, std::size_t n) const {
  return dn_.data() + Offset(frame_seed, n);
}

}  // namespace silbench::sim::render
