// Low-poly meshes for a grown tree's many small parts (private to sim/src): a six-sided twig
// and a six-triangle leaflet, in the frames of stem.gltf and leaf.gltf (a unit cylinder along z
// from -0.5 to 0.5; a blade along x from 0 to 1, y from -0.5 to 0.5) and with their textures, so
// that a crown of ten thousand leaflets stays within llvmpipe's triangle budget
// (docs/rendering.md).
#pragma once

#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim {

// `stem`'s and `leaf`'s first primitive give the texture and base colour (none when absent).
render::Asset TwigAsset(const render::Asset& stem);
render::Asset LeafletAsset(const render::Asset& leaf);

}  // namespace silbench::sim
