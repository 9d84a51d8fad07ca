// A colour camera taking a still view (the litchi rigs' cameras; docs/error_sources.md): the
// exposure (set, or the auto exposure's, metered on the same view as a camera that has been
// running has converged), the optics' blur (a Gaussian point spread), the lens's distortion
// (LensWarp) and the imager's shot and read noise (imager.h). `imaging: ideal` is the camera as
// it was before these models: the render as lit, plus Gaussian noise of rgb_noise_std DN.
// The renderer draws the pinhole view at the exposure's light scale; these are the steps around
// it. SI units unless the name says otherwise.
#pragma once

#include <array>
#include <cstdint>

#include "silbench/core/image.h"
#include "silbench/sim/render/imager.h"

namespace silbench::sim::render {

enum class Imaging { kIdeal, kPhysical };

// Keys: those of a litchi camera's section (`stereo.*`, `rgbd.*`).
struct ColourCameraConfig {
  Imaging imaging = Imaging::kPhysical;
  ExposureMode exposure_mode = ExposureMode::kAuto;
  double exposure_ms = 10.0;  // manual and shutter priority
  double gain = 1.0;          // manual
  AutoExposureConfig auto_exposure;
  ImagerConfig imager;
  // Standard deviation of the optics' point spread (diffraction, residual aberration and
  // defocus over the working range, the colour filter's interpolation), px; 0 = sharp.
  double psf_sigma_px = 0.0;
  // The lens's Brown-Conrady k1, k2, p1, p2, k3 (OpenCV's order): the images are formed
  // through it. `reports_distortion`: the intrinsics the camera hands out carry it (a D435's
  // colour stream reports zeros whatever its lens does).
  bool lens_distortion = true;
  std::array<double, 5> distortion{};
  bool reports_distortion = true;
  double rgb_noise_std = 0.0;  // DN, Gaussian, on top of the imager's (the only noise if ideal)
  // A colour filter array: each pixel samples one colour (an RGGB Bayer pattern), the noise is
  // the sample's, and the camera interpolates the other two (bilinear demosaicing), as a
  // colour industrial camera's driver does: colour fringes at sharp edges, noise correlated
  // between neighbours. false: every pixel samples all three.
  bool bayer = true;
  // Rolling shutter: the rows are exposed one after another over this readout time (top row
  // first, the capture time at the middle row); 0 = a global shutter. Only a moving camera
  // shows it.
  double rolling_shutter_ms = 0.0;

  // ConfigError: exposure_ms, gain, auto_exposure.*, imager.*, psf_sigma_px, distortion,
  // rgb_noise_std, rolling_shutter_ms.
  void Validate() const;
};

// The setting of a still view: the set one (manual), or what the auto exposure converges to on
// `probe` (the view drawn at light scale 1): exposure then gain (auto), or the gain at
// exposure_ms (shutter priority). Trusts its config.
ExposureSetting StillExposure(const ColourCameraConfig& camera, double illuminance_lux,
                              const ImageRgb8& probe);

// Blurs with a Gaussian of standard deviation sigma_px (separable, integer taps summing to
// 2^14 out to 3 sigma, edges clamped): the same bytes on every machine. No-op for sigma_px 0.
void ApplyPsf(double sigma_px, ImageRgb8* rgb);

// The RGGB samples of a colour image (R at even rows and columns, B at odd ones, G between): a
// one-channel image of its size.
Image<std::uint8_t> BayerMosaic(const ImageRgb8& rgb);
// Bilinear demosaicing of RGGB samples (each missing colour the mean of its nearest samples of
// that colour; borders mirrored).
ImageRgb8 Demosaic(const Image<std::uint8_t>& raw);

}  // namespace silbench::sim::render
