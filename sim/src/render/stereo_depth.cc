#include "silbench/sim/render/stereo_depth.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/core/random.h"

namespace silbench::sim::render {
namespace {

// A uniform number in [0, 1) from a 64-bit hash (its top 53 bits).
double Uniform(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// No depth where the colour pixel is black or saturated white in every channel.
void TextureHoles(const DepthNoiseConfig& c, const ImageRgb8& colour, float* z) {
  if (colour.data.empty()) return;
  const std::size_t n = static_cast<std::size_t>(colour.width) * colour.height;
  const std::uint8_t* p = colour.data.data();
  for (std::size_t i = 0; i < n; ++i, p += 3) {
    const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
    if (hi < c.dark_level || lo >= c.saturated_level) z[i] = 0.0f;
  }
}

// The stereo shadow left of each near surface and the flying or missing pixels on its other
// sides, from the true depth `t` into `z`.
void DepthEdges(const DepthNoiseConfig& c, std::uint64_t seed, double fx_px,
                const std::vector<float>& t, int w, int h, float* z) {
  const auto jump = static_cast<float>(c.edge_jump);
  const auto W = static_cast<std::size_t>(w);
  // The far pixel f next to the near pixel n: a depth between the two, or none.
  const auto fly = [&](std::size_t f, std::size_t n) {
    if (z[f] == 0.0f) return;
    const std::uint64_t hash = Mix64(seed ^ Mix64(f));
    const double u = Uniform(hash);
    if (u >= c.flying_fraction) {
      z[f] = 0.0f;
      return;
    }
    const double mix = Uniform(Mix64(hash));
    z[f] = static_cast<float>(t[n] + mix * (t[f] - t[n]));
  };
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * W;
    for (int x = 0; x + 1 < w; ++x) {
      const std::size_t a = row + static_cast<std::size_t>(x), b = a + 1;
      if (t[b] > 0.0f && t[a] - t[b] > jump) {
        // a is far, b near: the shadow, f B (1/z_near - 1/z_far) px wide, ends at a.
        const double band = fx_px * c.baseline * (1.0 / t[b] - 1.0 / t[a]);
        const int n = std::max(1, static_cast<int>(std::lround(band)));
        for (int k = 0; k < n && x - k >= 0; ++k) {
          const std::size_t s = a - static_cast<std::size_t>(k);
          if (t[s] - t[b] > jump) z[s] = 0.0f;
        }
      } else if (t[a] > 0.0f && t[b] - t[a] > jump) {
        fly(b, a);  // the near surface's right edge
      }
    }
    if (y + 1 == h) continue;
    for (int x = 0; x < w; ++x) {
      const std::size_t a = row + static_cast<std::size_t>(x), b = a + W;
      if (t[b] > 0.0f && t[a] - t[b] > jump) fly(a, b);
      if (t[a] > 0.0f && t[b] - t[a] > jump) fly(b, a);
    }
  }
}

// The matching error field: `gaussian` box-filtered over window x window (clamped at the
// borders) and rescaled to unit variance.
std::vector<float> CorrelatedField(const float* gaussian, int w, int h, int window) {
  const auto W = static_cast<std::size_t>(w) + 1;
  std::vector<double> sum(W * (static_cast<std::size_t>(h) + 1), 0.0);
  for (int y = 0; y < h; ++y) {
    double run = 0.0;
    for (int x = 0; x < w; ++x) {
      run += gaussian[static_cast<std::size_t>(y) * w + x];
      sum[(y + 1) * W + x + 1] = sum[y * W + x + 1] + run;
    }
  }
  std::vector<float> field(static_cast<std::size_t>(w) * h);
  const int r0 = window / 2, r1 = window - 1 - r0;
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - r0), y1 = std::min(h, y + r1 + 1);
    for (int x = 0; x < w; ++x) {
      const int x0 = std::max(0, x - r0), x1 = std::min(w, x + r1 + 1);
      const double s = sum[y1 * W + x1] - sum[y0 * W + x1] - sum[y1 * W + x0] + sum[y0 * W + x0];
      const double count = static_cast<double>((y1 - y0) * (x1 - x0));
      field[static_cast<std::size_t>(y) * w + x] = static_cast<float>(s / std::sqrt(count));
    }
  }
  return field;
}

}  // namespace

void ApplyStereoDepth(const DepthNoiseConfig& c, const float* gaussian, std::uint64_t seed,
                      double fx_px, const ImageRgb8& colour, DepthImage* depth) {
  const int w = depth->width, h = depth->height;
  float* z = depth->data.data();
  const std::size_t n = depth->data.size();
  const auto lo = static_cast<float>(c.min_range), hi = static_cast<float>(c.max_range);
  if (!c.enabled) {
    for (std::size_t i = 0; i < n; ++i) z[i] = (z[i] < lo || z[i] > hi) ? 0.0f : z[i];
    return;
  }
  const std::vector<float> truth(z, z + n);
  TextureHoles(c, colour, z);
  if (c.edge_jump > 0.0) DepthEdges(c, seed, fx_px, truth, w, h, z);
  const std::vector<float> field = CorrelatedField(gaussian, w, h, c.window_px);
  const auto k = static_cast<float>(c.subpixel / (DepthFocalPx(c, w) * c.baseline));
  const auto q = static_cast<float>(c.quantization);
  for (std::size_t i = 0; i < n; ++i) {
    const float v = z[i];
    float noisy = v + v * v * k * field[i];
    if (q > 0.0f) noisy = q * static_cast<float>(static_cast<std::int32_t>(noisy / q + 0.5f));
    z[i] = (v > 0.0f && noisy >= lo && noisy <= hi) ? noisy : 0.0f;
  }
}

}  // namespace silbench::sim::render
