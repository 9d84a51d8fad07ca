// The depth of an active stereo camera (a RealSense D435: two IR imagers 50 mm apart and a
// projector; docs/error_sources.md, "RGB-D depth"), as an equivalent model applied to the true
// depth the renderer drew, aligned to the colour camera:
//  - the matching error of RMS_z = z^2 s / (f_d B), correlated over the matching window: a
//    standard-normal field box-filtered over window_px x window_px and rescaled to unit
//    variance, so a plane's depth is wavy rather than grainy and a median over a fruit does not
//    average it away;
//  - the stereo shadow: left of a near surface (depth referenced to the left imager, the
//    projector and right imager to its right) the far surface is seen by one imager only, a
//    band of f B (1/z_near - 1/z_far) pixels without depth;
//  - flying pixels on the other sides of a depth edge: the far pixel next to the near one gets a
//    depth between the two surfaces (the window straddles both) with probability
//    flying_fraction, else none;
//  - no depth where the colour image is black (dark_level: no texture even under the projector)
//    or saturated white (saturated_level: a specular highlight washes out the pattern);
//  - quantisation and the valid range, as the per-pixel model (sensor_noise.h).
#pragma once

#include <cstdint>

#include "silbench/core/image.h"
#include "silbench/sim/render/sensor_noise.h"

namespace silbench::sim::render {

// `gaussian`: one standard-normal draw per pixel; `seed` draws the flying pixels; `fx_px` is the
// depth image's focal length (the colour camera's, the depth being aligned to it); `colour`: the
// view's colour image before its noise, the depth image's size, or empty (no dark and saturated
// holes). Depth in metres, 0 = invalid. Trusts its inputs (config validated, sizes matching).
void ApplyStereoDepth(const DepthNoiseConfig& config, const float* gaussian, std::uint64_t seed,
                      double fx_px, const ImageRgb8& colour, DepthImage* depth);

}  // namespace silbench::sim::render
