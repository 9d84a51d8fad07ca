// How a colour imager turns the rendered scene into 8-bit pixels: exposure, gain, shot and read
// noise, and the auto exposure that picks exposure and gain (docs/error_sources.md).
//
// Radiometry. The renderer's linear value 1.0 is a white Lambertian surface lit by the whole
// scene illuminance (`illuminance_lux`). Through a lens of f-number N and transmission T it puts
// E_px = E * T / (4 N^2) lux on the sensor (the camera equation); at 555 nm one lux is
// 4.09e3 photons / (um^2 s), so a pixel of pitch a collects
//   rate_white = E_px * 4.09e3 * a^2 * QE   electrons / s.
// At exposure t and analog gain g a rendered value I gives I * rate_white * t electrons and
//   DN = 255 * min(1, g * I * rate_white * t / full_well)
// (unity gain maps the full well to 255): the image is the render times the exposure scale
// s = g * rate_white * t / full_well. Noise in DN: g * 255 / full_well * sqrt(e + read^2) for e
// collected electrons, so at one brightness a short exposure (more gain) is noisier.
//
// Auto exposure, as a camera's AE loop: it meters the mean level of the last frame and, when that
// is off its target by more than the tolerance, sets the exposure (within its limits) first and
// then the gain that bring the mean to the target. The first frame is metered on a render of the
// same scene (the camera ran, and its AE converged, before the first recorded frame).
#pragma once

#include <array>
#include <cstdint>

#include "silbench/core/image.h"

namespace silbench::sim::render {

// The sensor and lens (defaults: the D455's colour imager, an OmniVision OV9782, 3 um global
// shutter pixels; values in docs/error_sources.md). Keys: those of `camera.imager`.
struct ImagerConfig {
  double pixel_um = 3.0;            // pixel pitch
  double quantum_efficiency = 0.6;  // 0..1, at 555 nm
  double full_well_e = 10000.0;     // electrons
  double read_noise_e = 4.0;        // electrons RMS
  double f_number = 2.0;
  double lens_transmission = 0.9;  // 0..1
  double max_gain = 16.0;          // analog gain limit (1 = unity)
  bool noise = true;               // shot + read noise; false: noise-free pixels

  void Validate() const;  // ConfigError: pixel_um, quantum_efficiency, ...
};

// Who chooses exposure and gain: the AE both (auto), the AE the gain at a fixed exposure
// (shutter priority), or nobody (manual: the scene's exposure and gain).
enum class ExposureMode { kAuto, kShutterPriority, kManual };

// Keys: those of `camera.auto_exposure`.
struct AutoExposureConfig {
  double target = 0.4;      // mean level the AE aims for, fraction of full scale
  double tolerance = 0.05;  // relative error of the mean the AE lets stand
  double min_ms = 0.02;     // AE exposure limits (OV9782: 20 us; 50 Hz anti-banding: 30 ms)
  double max_ms = 30.0;

  void Validate() const;  // ConfigError: target, tolerance, min_ms, max_ms
};

struct ExposureSetting {
  double exposure_s = 0.0;
  double gain = 1.0;
};

// Electrons per second a pixel collects from a rendered value of 1.0.
// These functions trust their configs (validated by the rig's); none of them throws.
double WhiteElectronRate(const ImagerConfig& imager, double illuminance_lux);

// The factor that turns the rendered value into the 8-bit level (before clipping).
double ExposureScale(const ImagerConfig& imager, double illuminance_lux,
                     const ExposureSetting& setting);

// The setting that gives exposure scale `scale`: exposure within [min_s, max_s] first, then gain
// within [1, max_gain] (under the limits the image stays darker).
ExposureSetting SettingForScale(const ImagerConfig& imager, double illuminance_lux, double scale,
                                double min_s, double max_s);

// The exposure scale at which the mean level of `render` (drawn at scale 1) times the scale,
// clipped at 255, reaches target * 255 (bisection on the histogram; saturation counted).
double ScaleForTarget(const ImageRgb8& render, double target);

// The AE's setting for the next frame after one taken at `current` whose noise-free mean level
// was `mean_level` (0..255): unchanged while within the tolerance of the target, else the
// setting whose scale brings the mean to the target (the level is linear in the scale below
// saturation). Shutter priority keeps current.exposure_s; manual keeps `current`.
ExposureSetting NextExposure(const ImagerConfig& imager, const AutoExposureConfig& ae,
                             ExposureMode mode, double illuminance_lux,
                             const ExposureSetting& current, double mean_level);

// Mean level of an 8-bit image, 0..255 (all channels).
double MeanLevel(const ImageRgb8& image);

// Noise standard deviation for each 8-bit level at `gain`, in 1/256 DN, with `extra_std_dn`
// (additive Gaussian read-out noise of the ISP) in quadrature; zeros when imager.noise is off and
// extra_std_dn is 0.
std::array<std::uint16_t, 256> NoiseSigmaQ8(const ImagerConfig& imager, double gain,
                                            double extra_std_dn);

// Adds sigma[level] * z to every sample (z: one standard-normal draw per sample, x 4096, from
// NoiseBank::GaussianQ12), rounded to whole DN and clamped to 0..255. Fixed point throughout:
// the noise is exact to 1/256 DN of sigma and 1/4096 of z, and the same on every machine.
// `z_q12` must hold rgb->data.size() values (not checked).
void ApplyImagerNoise(const std::array<std::uint16_t, 256>& sigma_q8, const std::int16_t* z_q12,
                      ImageRgb8* rgb);
// The same into `out` (resized to `in`'s shape): one pass instead of a copy and the noise.
void ApplyImagerNoise(const std::array<std::uint16_t, 256>& sigma_q8, const std::int16_t* z_q12,
                      const ImageRgb8& in, ImageRgb8* out);

}  // namespace silbench::sim::render
