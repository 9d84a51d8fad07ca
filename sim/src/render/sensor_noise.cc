#include "silbench/sim/render/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/core/random.h"

namespace silbench::sim::render {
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
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.14159265358979323846);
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
  return 0.5 * width / std::tan(0.5 * config.hfov_deg * 3.14159265358979323846 / 180.0);
}

void ApplyDepthNoise(const DepthNoiseConfig& config, std::uint64_t frame_seed, DepthImage* depth) {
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
    for (int y = 0; y < h; ++y) {
      float* r = z + static_cast<std::size_t>(y) * W;
      for (std::size_t x = 0; x + 1 < W; ++x) {
        if (std::abs(r[x] - r[x + 1]) > jump) cur[r[x] > r[x + 1] ? x : x + 1] = 1;
      }
      if (y + 1 < h) {
        const float* d = r + W;
        for (std::size_t x = 0; x < W; ++x) {
          if (std::abs(r[x] - d[x]) > jump) (r[x] > d[x] ? cur : below)[x] = 1;
        }
      }
      for (std::size_t x = 0; x < W; ++x) {
        if (cur[x]) r[x] = 0.0f;
      }
      std::swap(cur, below);
      std::fill(below.begin(), below.end(), 0);
    }
  }
  const auto lo = static_cast<float>(config.min_range);
  const auto hi = static_cast<float>(config.max_range);
  if (!config.enabled) {
    for (std::size_t i = 0; i < n; ++i) {
      if (z[i] < lo || z[i] > hi) z[i] = 0.0f;
    }
    return;
  }
  const auto k = static_cast<float>(config.subpixel / (DepthFocalPx(config, w) * config.baseline));
  const auto q = static_cast<float>(config.quantization);
  const float inv_q = q > 0.0f ? 1.0f / q : 0.0f;
  const float* table = GaussianTable();
  ForEachTableIndex(frame_seed, n, [&](std::size_t i, std::uint64_t idx) {
    const float g = table[idx];
    float v = z[i];
    if (v <= 0.0f) return;
    v += v * v * k * g;
    // v > 0 here (noise is tiny against range), so truncation of v / q + 0.5 rounds.
    if (q > 0.0f && v > 0.0f)
      v = q * static_cast<float>(static_cast<std::int64_t>(v * inv_q + 0.5f));
    z[i] = (v < lo || v > hi) ? 0.0f : v;
  });
}

void ApplyRgbNoise(double std_dn, std::uint64_t frame_seed, ImageRgb8* rgb) {
  if (std_dn <= 0.0) return;
  // round(v + s g) = v + round(s g) for integer v, so the noise is tabulated in whole DN.
  const float* table = GaussianTable();
  std::int16_t dn[kTableSize];
  for (std::size_t k = 0; k < kTableSize; ++k) {
    dn[k] = static_cast<std::int16_t>(std::clamp(std::lround(std_dn * table[k]), -255L, 255L));
  }
  std::uint8_t* p = rgb->data.data();
  ForEachTableIndex(frame_seed, rgb->data.size(), [&](std::size_t i, std::uint64_t idx) {
    const int v = static_cast<int>(p[i]) + dn[idx];
    p[i] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
  });
}

}  // namespace silbench::sim::render
