// Seeded procedural textures for domain randomisation: a variant number picks a pattern (value
// noise, stripes, blocks or speckle) with its frequency, angle and contrast. Values stay in
// [0.45, 1] of white, so the item colour that multiplies them keeps its hue.
#pragma once

#include <cstdint>

#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim::render {

// Uniform in [0, 1) from a hash of h.
double Hash01(std::uint64_t h);

// Periodic value noise in [0, 1] at (u, v) on a `cells` x `cells` lattice over the unit square,
// smoothly interpolated. cells > 0 (not checked).
double ValueNoise(std::uint64_t seed, double u, double v, int cells);

// A size x size RGBA texture (tileable), the same bytes for the same variant.
// size > 0 (not checked).
TextureImage ProceduralTexture(std::uint64_t variant, int size = 128);

// Gives every primitive of `asset` the texture of `variant` (replacing its own, or adding one to
// an untextured asset); variant 0 leaves the asset as it is.
void ApplyTextureVariant(std::uint64_t variant, Asset* asset);

}  // namespace silbench::sim::render
