// The scene's lighting as the renderer takes it (float, world frame). Private to sim/src.
#pragma once

#include "silbench/sim/render/renderer.h"
#include "silbench/sim/stage_config.h"

namespace silbench::sim {

inline render::Lighting ToRenderLighting(const LightingConfig& l) {
  render::Lighting out;
  out.sun_direction_W = l.sun_direction.cast<float>();
  out.sun_color = l.sun_color.cast<float>();
  out.ambient = l.ambient.cast<float>();
  return out;
}

}  // namespace silbench::sim
