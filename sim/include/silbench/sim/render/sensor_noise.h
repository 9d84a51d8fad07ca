// Sensor noise models of the RGB-D camera, seeded per frame (no global RNG).
//  - Depth: RealSense RMS model RMS_z = z^2 * s / (f_px * B) (shared/reference/sensors.md),
//    quantisation, valid range, and invalid pixels on the far side of depth jumps (stereo shadow).
//  - RGB: additive Gaussian read noise in DN.
// The Gaussian draws come from a counter-based hash of (seed, frame, pixel) into a 4096-entry
// inverse-CDF table, so the noise of a frame does not depend on what was drawn before it.
#pragma once

#include <cstdint>

#include "silbench/core/image.h"
#include "silbench/sim/scene/scene_config.h"

namespace silbench::sim::render {

// Standard normal quantiles at (k + 0.5) / 4096.
const float* GaussianTable();

// f_px of the depth imager: 0.5 * width / tan(HFOV / 2).
double DepthFocalPx(const DepthNoiseConfig& config, int width);

// Applies range limits, and when config.enabled, edge invalidation, noise and quantisation.
void ApplyDepthNoise(const DepthNoiseConfig& config, std::uint64_t frame_seed, DepthImage* depth);

// Adds Gaussian noise of `std_dn` to every channel (no-op for std_dn <= 0).
void ApplyRgbNoise(double std_dn, std::uint64_t frame_seed, ImageRgb8* rgb);

}  // namespace silbench::sim::render
