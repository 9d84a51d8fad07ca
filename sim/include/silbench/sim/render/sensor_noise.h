// Sensor noise models of the RGB-D camera, seeded per frame (no global RNG).
//  - Depth: RealSense RMS model RMS_z = z^2 * s / (f_px * B) (shared/reference/sensors.md),
//    quantisation, valid range, and invalid pixels on the far side of depth jumps (stereo shadow).
//  - RGB: additive Gaussian read noise in DN.
// A run draws its Gaussian samples once (NoiseBank: a counter-based hash of the run seed into a
// 4096-entry inverse-CDF table); each frame reads a window of them at an offset drawn from the
// frame's seed. Within a frame the samples are independent; a frame's noise does not depend on
// what other frames drew, so frames stay reproducible one by one.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/core/image.h"

namespace silbench::sim::render {

// The depth imager's error model (a RealSense stereo depth camera). Keys: those of the scene's
// `depth:` section ("noise" is `enabled`).
struct DepthNoiseConfig {
  bool enabled = true;
  double baseline = 0.095;      // m, D455 stereo baseline
  double hfov_deg = 87.0;       // depth imager FOV, sets f_px of the RMS model
  double subpixel = 0.08;       // px, matching error s of RMS_z = z^2 s / (f_px B)
  double quantization = 0.001;  // m (1 mm units)
  double min_range = 0.4;       // m; closer is invalid (0)
  double max_range = 6.0;       // m; farther is invalid (0)
  double edge_jump = 0.05;      // m; a pixel next to a jump larger than this is invalid; 0 = off
  // kIid: the error drawn independently per pixel (the tube bench's D455, as before);
  // kStereoMatching: a D435-class camera's (stereo_depth.h: correlated over the matching window,
  // the stereo shadow and flying pixels at depth edges, holes on black and saturated surfaces).
  enum class Model { kIid, kStereoMatching } model = Model::kIid;
  int window_px = 9;             // the matching window in the depth image's pixels
  double flying_fraction = 0.5;  // of the far pixels at a depth edge (not in the shadow)
  int dark_level = 4;            // DN: colour pixels with every channel below it: no depth
  int saturated_level = 250;     // DN: every channel at or above it: no depth

  // ConfigError: baseline, hfov_deg, ..., window_px, flying_fraction, dark_level, saturated_level
  void Validate() const;
};

// Standard normal quantiles at (k + 0.5) / 4096.
const float* GaussianTable();

// f_px of the depth imager: 0.5 * width / tan(HFOV / 2).
double DepthFocalPx(const DepthNoiseConfig& config, int width);

class NoiseBank {
 public:
  // `size` standard-normal draws, and the same draws times rgb_std_dn rounded to whole DN; with
  // `q12` also the draws in fixed point (x 4096, int16) for ApplyImagerNoise.
  NoiseBank(std::uint64_t run_seed, std::size_t size, double rgb_std_dn, bool q12 = false);
  // n contiguous samples for a frame; n <= size / 2.
  // std::logic_error otherwise, and from GaussianQ12 when the bank was built without q12.
  const float* Gaussian(std::uint64_t frame_seed, std::size_t n) const;
  const std::int8_t* RgbDn(std::uint64_t frame_seed, std::size_t n) const;
  const std::int16_t* GaussianQ12(std::uint64_t frame_seed, std::size_t n) const;

 private:
  std::size_t Offset(std::uint64_t frame_seed, std::size_t n) const;
  std::vector<float> gaussian_;
  std::vector<std::int8_t> dn_;
  std::vector<std::int16_t> q12_;
};

// A NoiseBank made when first asked for (a rig's camera that takes no view never pays for its
// millions of draws); the same bank as built at once. Not thread-safe.
class LazyNoiseBank {
 public:
  LazyNoiseBank(std::uint64_t run_seed, std::size_t size, double rgb_std_dn, bool q12)
      : run_seed_(run_seed), size_(size), rgb_std_dn_(rgb_std_dn), q12_(q12) {}
  const NoiseBank& operator*() {
    if (!bank_) bank_ = std::make_unique<NoiseBank>(run_seed_, size_, rgb_std_dn_, q12_);
    return *bank_;
  }
  const NoiseBank* operator->() { return &**this; }

 private:
  std::uint64_t run_seed_;
  std::size_t size_;
  double rgb_std_dn_;
  bool q12_;
  std::unique_ptr<NoiseBank> bank_;
};

// Applies range limits, and when config.enabled, edge invalidation, noise and quantisation.
// `gaussian` holds one standard-normal sample per pixel (unused when noise is off).
// Depth in metres, 0 = invalid. Neither the config nor the sample count is checked here.
void ApplyDepthNoise(const DepthNoiseConfig& config, const float* gaussian, DepthImage* depth);

// Adds per-sample noise in whole DN (one value per channel sample) and clamps to 0..255.
// `dn` must hold rgb->data.size() values (not checked).
void ApplyRgbNoise(const std::int8_t* dn, ImageRgb8* rgb);

}  // namespace silbench::sim::render
