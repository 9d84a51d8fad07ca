#include "silbench/sim/render/imager.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "silbench/core/config_error.h"

namespace silbench::sim::render {

void ImagerConfig::Validate() const {
  check::InRange("pixel_um", pixel_um, 0.5, 20.0);
  check::InRange("quantum_efficiency", quantum_efficiency, 0.01, 1.0);
  check::InRange("full_well_e", full_well_e, 100.0, 1.0e6);
  check::InRange("read_noise_e", read_noise_e, 0.0, 1000.0);
  check::InRange("f_number", f_number, 0.7, 32.0);
  check::InRange("lens_transmission", lens_transmission, 0.01, 1.0);
  check::InRange("max_gain", max_gain, 1.0, 1024.0);
}

void AutoExposureConfig::Validate() const {
  check::InRange("target", target, 0.01, 0.99);
  check::InRange("tolerance", tolerance, 0.0, 0.5);
  check::InRange("min_ms", min_ms, 0.001, 1000.0);
  check::InRange("max_ms", max_ms, min_ms, 1000.0);
}

double WhiteElectronRate(const ImagerConfig& imager, double illuminance_lux) {
  constexpr double kPhotonsPerLuxUm2 = 4.09e3;  // photons / (um^2 s) per lux at 555 nm
  const double on_sensor =
      illuminance_lux * imager.lens_transmission / (4.0 * imager.f_number * imager.f_number);
  return on_sensor * kPhotonsPerLuxUm2 * imager.pixel_um * imager.pixel_um *
         imager.quantum_efficiency;
}

double ExposureScale(const ImagerConfig& imager, double illuminance_lux,
                     const ExposureSetting& setting) {
  return setting.gain * WhiteElectronRate(imager, illuminance_lux) * setting.exposure_s /
         imager.full_well_e;
}

ExposureSetting SettingForScale(const ImagerConfig& imager, double illuminance_lux, double scale,
                                double min_s, double max_s) {
  const double rate = WhiteElectronRate(imager, illuminance_lux);
  const double unity_exposure = scale * imager.full_well_e / std::max(rate, 1e-30);
  ExposureSetting s;
  s.exposure_s = std::clamp(unity_exposure, min_s, max_s);
  s.gain = std::clamp(unity_exposure / s.exposure_s, 1.0, imager.max_gain);
  return s;
}

double MeanLevel(const ImageRgb8& image) {
  std::uint64_t sum = 0;
  for (const std::uint8_t v : image.data) sum += v;
  return image.data.empty() ? 0.0 : static_cast<double>(sum) / image.data.size();
}

double ScaleForTarget(const ImageRgb8& render, double target) {
  std::array<std::uint64_t, 256> histogram{};
  for (const std::uint8_t v : render.data) ++histogram[v];
  const double n = static_cast<double>(std::max<std::size_t>(render.data.size(), 1));
  const auto mean_at = [&](double scale) {
    double sum = 0.0;
    for (int v = 0; v < 256; ++v) {
      sum += static_cast<double>(histogram[v]) * std::min(255.0, scale * v);
    }
    return sum / n;
  };
  // The mean rises monotonically with the scale: bisect in log scale over 2^-20 .. 2^20.
  double lo = -20.0, hi = 20.0;
  const double goal = target * 255.0;
  if (mean_at(std::exp2(hi)) <= goal) return std::exp2(hi);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mean_at(std::exp2(mid)) < goal ? lo : hi) = mid;
  }
  return std::exp2(0.5 * (lo + hi));
}

ExposureSetting NextExposure(const ImagerConfig& imager, const AutoExposureConfig& ae,
                             ExposureMode mode, double illuminance_lux,
                             const ExposureSetting& current, double mean_level) {
  if (mode == ExposureMode::kManual) return current;
  const double goal = ae.target * 255.0;
  if (std::abs(mean_level - goal) <= ae.tolerance * goal) return current;
  const double scale = ExposureScale(imager, illuminance_lux, current) * goal /
                       std::max(mean_level, 0.5);  // a black frame: one step up, not infinity
  const bool shutter = mode == ExposureMode::kShutterPriority;
  return SettingForScale(imager, illuminance_lux, scale,
                         shutter ? current.exposure_s : ae.min_ms * 1e-3,
                         shutter ? current.exposure_s : ae.max_ms * 1e-3);
}

std::array<std::uint16_t, 256> NoiseSigmaQ8(const ImagerConfig& imager, double gain,
                                            double extra_std_dn) {
  std::array<std::uint16_t, 256> sigma{};
  const double dn_per_e = gain * 255.0 / imager.full_well_e;
  for (int v = 0; v < 256; ++v) {
    double var = extra_std_dn * extra_std_dn;
    if (imager.noise) {
      const double electrons = v / dn_per_e;
      var += dn_per_e * dn_per_e * (electrons + imager.read_noise_e * imager.read_noise_e);
    }
    // sigma * z * 2^20 stays in int32 for sigma below 255 DN (|z| < 5 in the bank).
    sigma[static_cast<std::size_t>(v)] =
        static_cast<std::uint16_t>(std::min(65535L, std::lround(256.0 * std::sqrt(var))));
  }
  return sigma;
}

namespace {

// `n` samples from `in` to `out` (which may be `in`). The level's sigma is gathered into a small
// buffer first (a table lookup no SIMD unit of the baseline ISA does), so that the arithmetic
// runs as one vectorised loop: 16-bit products split into their halves, no 32-bit multiply.
void NoiseSamples(const std::uint16_t* sigma_q8, const std::int16_t* z_q12, const std::uint8_t* in,
                  std::uint8_t* out, std::size_t n) {
  constexpr std::size_t kChunk = 2048;
  alignas(64) std::uint16_t s[kChunk];
  for (std::size_t i0 = 0; i0 < n; i0 += kChunk) {
    const std::size_t m = std::min(kChunk, n - i0);
    const std::uint8_t* a = in + i0;
    std::uint8_t* b = out + i0;
    const std::int16_t* z = z_q12 + i0;
    for (std::size_t i = 0; i < m; ++i) s[i] = sigma_q8[a[i]];
    for (std::size_t i = 0; i < m; ++i) {
      // |sigma_q8 * z_q12| < 65536 * 20480 < 2^31. floor(x + 0.5) of the noise in DN (prod is
      // DN * 2^20); the arithmetic shift floors.
      const std::int32_t prod = static_cast<std::int32_t>(s[i]) * z[i];
      const int dn = (prod + (1 << 19)) >> 20;
      const int v = a[i] + dn;
      b[i] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }
}

}  // namespace

void ApplyImagerNoise(const std::array<std::uint16_t, 256>& sigma_q8, const std::int16_t* z_q12,
                      ImageRgb8* rgb) {
  NoiseSamples(sigma_q8.data(), z_q12, rgb->data.data(), rgb->data.data(), rgb->data.size());
}

void ApplyImagerNoise(const std::array<std::uint16_t, 256>& sigma_q8, const std::int16_t* z_q12,
                      const ImageRgb8& in, ImageRgb8* out) {
  if (out->width != in.width || out->height != in.height || out->channels != in.channels) {
    *out = ImageRgb8(in.width, in.height, in.channels);
  }
  NoiseSamples(sigma_q8.data(), z_q12, in.data.data(), out->data.data(), in.data.size());
}

}  // namespace silbench::sim::render
