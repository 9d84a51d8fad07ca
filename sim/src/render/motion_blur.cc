#include "motion_blur.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace silbench::sim::render {

int BlurSubframeCount(const CameraModel& camera, const std::vector<Eigen::Vector3d>& box_W,
                      double speed_mps, double exposure_s, double max_step_px, int max_subframes) {
  double z_min = 1e9;
  for (const Eigen::Vector3d& corner : box_W) {
    z_min = std::min(z_min, (camera.X_WC.inverse() * corner).z());
  }
  z_min = std::max(z_min, 0.1);
  const double blur_px = speed_mps * exposure_s * camera.intrinsics.fx / z_min;
  const int n = static_cast<int>(std::ceil(blur_px / max_step_px));
  return std::clamp(n, 1, max_subframes);
}

SimTime SubframeTime(SimTime t0, SimTime exposure, int i, int n) {
  return t0 + (exposure * (2 * i + 1)) / (2 * n);
}

void BlurInto(Renderer& renderer, const CameraModel& camera, double near, double far,
              const SubframePlan& s, const RowBand& fresh, const Lighting& light,
              BlurScratch* scratch, RenderOutput* out) {
  const int width = camera.intrinsics.width, height = camera.intrinsics.height;
  const int n = static_cast<int>(s.items.size());
  const RowBand& band = s.band;
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 3;
  const std::size_t pixels =
      static_cast<std::size_t>(band.end - band.begin) * static_cast<std::size_t>(width);
  RenderOutput& sub = scratch->subframe;
  if (sub.rgb.width != width || sub.rgb.height != height) sub.rgb = ImageRgb8(width, height, 3);
  if (out->rgb.width != width || out->rgb.height != height) out->rgb = ImageRgb8(width, height, 3);
  std::uint8_t* band_rgb = out->rgb.data.data() + static_cast<std::size_t>(band.begin) * row_bytes;
  // RGBA sums; up to 64 sub-frames of 8 bits fit.
  std::vector<std::uint16_t>& acc = scratch->rgba_sum;
  acc.assign(4 * pixels, 0);
  const auto add_rgb = [&](const ImageRgb8& image) {
    const std::uint8_t* src = image.data.data() + static_cast<std::size_t>(band.begin) * row_bytes;
    for (std::size_t i = 0; i < pixels; ++i) {
      for (std::size_t c = 0; c < 3; ++c) {
        acc[4 * i + c] = static_cast<std::uint16_t>(acc[4 * i + c] + src[3 * i + c]);
      }
    }
  };
  for (int i = 0; i < n; ++i) {
    const std::vector<DrawItem>& items = s.items[static_cast<std::size_t>(i)];
    if (i == s.mid) {
      add_rgb(out->rgb);  // the capture render
    } else if (s.mid < 0 && i == 0) {
      // Drawn over the fresh rows: outside the band they are any sub-frame's.
      renderer.Render(camera, near, far, items, light, RenderRequest{true, false, false, fresh},
                      &sub);
      const std::size_t f = static_cast<std::size_t>(fresh.begin) * row_bytes;
      std::copy_n(sub.rgb.data.begin() + static_cast<std::ptrdiff_t>(f),
                  static_cast<std::size_t>(fresh.end - fresh.begin) * row_bytes,
                  out->rgb.data.begin() + static_cast<std::ptrdiff_t>(f));
      add_rgb(sub.rgb);
    } else {
      renderer.RenderAccumulate(camera, near, far, items, light, band, &acc);
    }
  }
  const float inv_n = 1.0f / static_cast<float>(n);
  for (std::size_t i = 0; i < pixels; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      band_rgb[3 * i + c] =
          static_cast<std::uint8_t>(static_cast<float>(acc[4 * i + c]) * inv_n + 0.5f);
    }
  }
}

}  // namespace silbench::sim::render
