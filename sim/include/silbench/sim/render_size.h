// The size of the renderer a rig draws with (a renderer shared between rigs must have it): the
// camera's image, padded under lens distortion (render/lens_warp.h).
#pragma once

namespace silbench::sim {

struct RenderSize {
  int width = 0, height = 0;
};

}  // namespace silbench::sim
