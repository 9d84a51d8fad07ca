#include "silbench/sim/render/colour_camera.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/core/config_error.h"

namespace silbench::sim::render {

void ColourCameraConfig::Validate() const {
  check::InRange("exposure_ms", exposure_ms, 0.001, 1000.0);
  check::InRange("gain", gain, 1.0, imager.max_gain);
  ValidateSection("auto_exposure", auto_exposure);
  ValidateSection("imager", imager);
  check::InRange("psf_sigma_px", psf_sigma_px, 0.0, 10.0);
  for (const double d : distortion) check::InRange("distortion", d, -1.0, 1.0);
  check::InRange("rgb_noise_std", rgb_noise_std, 0.0, 50.0);
  check::InRange("rolling_shutter_ms", rolling_shutter_ms, 0.0, 1000.0);
}

ExposureSetting StillExposure(const ColourCameraConfig& c, double illuminance_lux,
                              const ImageRgb8& probe) {
  const ExposureSetting set{c.exposure_ms * 1e-3, c.gain};
  if (c.exposure_mode == ExposureMode::kManual) return set;
  const double scale = ScaleForTarget(probe, c.auto_exposure.target);
  const bool shutter = c.exposure_mode == ExposureMode::kShutterPriority;
  return SettingForScale(c.imager, illuminance_lux, scale,
                         shutter ? set.exposure_s : c.auto_exposure.min_ms * 1e-3,
                         shutter ? set.exposure_s : c.auto_exposure.max_ms * 1e-3);
}

namespace {

// Taps of a Gaussian out to 3 sigma, rounded to sum to 2^14 (the centre takes the remainder).
std::vector<int> GaussianTaps(double sigma) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
  double sum = 0.0;
  for (int i = -r; i <= r; ++i)
    sum += w[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<int> taps(w.size());
  int total = 0;
  for (std::size_t i = 0; i < w.size(); ++i)
    total += taps[i] = static_cast<int>(std::lround(w[i] / sum * 16384.0));
  taps[static_cast<std::size_t>(r)] += 16384 - total;
  return taps;
}

}  // namespace

void ApplyPsf(double sigma_px, ImageRgb8* rgb) {
  if (!(sigma_px > 0.0) || rgb->data.empty()) return;
  const std::vector<int> taps = GaussianTaps(sigma_px);
  const int r = static_cast<int>(taps.size() / 2);
  const int w = rgb->width, h = rgb->height;
  std::vector<std::uint8_t> tmp(rgb->data.size());
  std::uint8_t* p = rgb->data.data();
  // Rows, then columns; each output rounded to a whole level. Inside a row each tap adds its
  // shifted row (vectorised); the r pixels at each end clamp their taps.
  std::vector<int> row_acc(static_cast<std::size_t>(w) * 3);
  const int lo = std::min(r, w), hi = std::max(lo, w - r);  // [lo, hi): no clamping
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = p + static_cast<std::size_t>(y) * w * 3;
    std::uint8_t* out = tmp.data() + static_cast<std::size_t>(y) * w * 3;
    std::fill(row_acc.begin(), row_acc.end(), 0);
    for (int k = 0; k <= 2 * r; ++k) {
      const int t = taps[static_cast<std::size_t>(k)];
      const std::uint8_t* s = row + 3 * (k - r);
      for (int i = 3 * lo; i < 3 * hi; ++i) row_acc[static_cast<std::size_t>(i)] += t * s[i];
    }
    for (int x = 0; x < w; ++x) {
      if (x == lo && hi > lo) x = hi;
      if (x >= w) break;
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int k = -r; k <= r; ++k) {
          const int xx = std::clamp(x + k, 0, w - 1);
          sum += taps[static_cast<std::size_t>(k + r)] * row[3 * xx + c];
        }
        row_acc[static_cast<std::size_t>(3 * x + c)] = sum;
      }
    }
    for (std::size_t i = 0; i < row_acc.size(); ++i)
      out[i] = static_cast<std::uint8_t>((row_acc[i] + 8192) >> 14);
  }
  std::vector<int> acc(static_cast<std::size_t>(w) * 3);
  for (int y = 0; y < h; ++y) {
    std::fill(acc.begin(), acc.end(), 0);
    for (int k = -r; k <= r; ++k) {
      const int yy = std::clamp(y + k, 0, h - 1);
      const std::uint8_t* src = tmp.data() + static_cast<std::size_t>(yy) * w * 3;
      const int t = taps[static_cast<std::size_t>(k + r)];
      for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += t * src[i];
    }
    std::uint8_t* out = p + static_cast<std::size_t>(y) * w * 3;
    for (std::size_t i = 0; i < acc.size(); ++i)
      out[i] = static_cast<std::uint8_t>((acc[i] + 8192) >> 14);
  }
}

Image<std::uint8_t> BayerMosaic(const ImageRgb8& rgb) {
  Image<std::uint8_t> raw(rgb.width, rgb.height, 1);
  for (int y = 0; y < rgb.height; ++y) {
    const std::uint8_t* p = &rgb.data[rgb.Index(0, y)];
    std::uint8_t* r = &raw.data[static_cast<std::size_t>(y) * rgb.width];
    for (int x = 0; x < rgb.width; ++x) {
      const int channel = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
      r[x] = p[3 * x + channel];
    }
  }
  return raw;
}

ImageRgb8 Demosaic(const Image<std::uint8_t>& raw) {
  const int w = raw.width, h = raw.height;
  ImageRgb8 out(w, h, 3);
  // Mirrored borders: index -1 is 1, index n is n - 2 (the same colour as the missing sample).
  const auto mx = [w](int x) { return x < 0 ? -x : (x >= w ? 2 * w - 2 - x : x); };
  const auto my = [h](int y) { return y < 0 ? -y : (y >= h ? 2 * h - 2 - y : y); };
  const auto at = [&](int x, int y) {
    return static_cast<int>(raw.data[static_cast<std::size_t>(my(y)) * w + mx(x)]);
  };
  for (int y = 0; y < h; ++y) {
    std::uint8_t* o = &out.data[out.Index(0, y)];
    for (int x = 0; x < w; ++x) {
      const int c = at(x, y);
      const int cross = (at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) + 2) / 4;
      const int diag =
          (at(x - 1, y - 1) + at(x + 1, y - 1) + at(x - 1, y + 1) + at(x + 1, y + 1) + 2) / 4;
      const int row = (at(x - 1, y) + at(x + 1, y) + 1) / 2;
      const int col = (at(x, y - 1) + at(x, y + 1) + 1) / 2;
      int r = 0, g = 0, b = 0;
      if (y % 2 == 0 && x % 2 == 0) {  // R
        r = c, g = cross, b = diag;
      } else if (y % 2 == 1 && x % 2 == 1) {  // B
        r = diag, g = cross, b = c;
      } else if (y % 2 == 0) {  // G on an R row
        r = row, g = c, b = col;
      } else {  // G on a B row
        r = col, g = c, b = row;
      }
      o[3 * x] = static_cast<std::uint8_t>(r);
      o[3 * x + 1] = static_cast<std::uint8_t>(g);
      o[3 * x + 2] = static_cast<std::uint8_t>(b);
    }
  }
  return out;
}

}  // namespace silbench::sim::render
