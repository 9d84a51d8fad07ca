// The litchi's look (the scene's `look: real`; private to sim/src), built from
// shared/reference/orchards.md §4-5 rather than drawn: fruit bodies round, ovoid or heart-shaped
// (wide at the stalk end, narrower at the apex, the stalk end sunken, one shoulder higher), their
// skin a tiling of polygonal plates with a central peak as a height map (the renderer bends the
// normal per pixel; 0.6 mm plates' relief), leathery with a weak highlight (roughness ~0.55), ripe
// skin red with yellow-green patches, half-mature skin green to yellow-green with a red blush on
// one side; and the orchard's ground (grass with leaf litter) and sky (a gradient to the horizon
// with clouds) as tileable textures. Every texture is a pure function of its seed and colours.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim {

enum class FruitShape { kRound = 0, kOvoid = 1, kHeart = 2 };
constexpr int kFruitShapes = 3;

// A fruit body: the stalk end at +z, the apex at -z; width (x, y) and length (z) 1, its bounds
// centred on the origin; u runs around the axis, v from the stalk end (0) to the apex (1).
// 16 slices x 12 stacks (352 triangles).
render::MeshPrimitive FruitBody(FruitShape shape);

// The length over width a fruit of `shape` is drawn with, for u uniform in [0, 1): round
// 1.00-1.05, ovoid 1.05-1.20, heart (flattened) 0.92-1.02 (the reference's cultivar ranges).
double FruitElongation(FruitShape shape, double u);

// A fruit's skin, `width` x `height` (u x v): its relief (height in the red channel) and its
// colours (RGB in 0..1 of white, of the relief's size: the plates' peaks a little darker).
// Ripe: `main` (the ripe red) with patches of `second` (yellow-green); half-mature: `main`
// (green to yellow-green) with a blush of `second` (red). width, height > 0 (not checked).
struct SkinHeights {
  int width = 0, height = 0;
  std::vector<double> values;  // row-major, 0..1
  SkinHeights(std::uint64_t seed, int width = 256, int height = 128);
  double at(int x, int y) const { return values[static_cast<std::size_t>(y) * width + x]; }
};
render::TextureImage FruitSkinRelief(const SkinHeights& heights);
render::TextureImage FruitSkinColour(bool ripe, const Eigen::Vector3d& main,
                                     const Eigen::Vector3d& second, std::uint64_t seed,
                                     const SkinHeights& heights);

// The fruit asset of `shape`: its body with the skin of (ripe, seed), relief and gloss. The item
// colour that multiplies it should be near white (the fruit's own variation of its class colour).
render::Asset LitchiFruitAsset(FruitShape shape, bool ripe, const Eigen::Vector3d& main,
                               const Eigen::Vector3d& second, std::uint64_t seed);

// The orchard floor: grass of `color`'s mean, lighter and darker tufts, bare soil and fallen
// leaves; tileable, size x size over 2 m x 2 m.
render::TextureImage GroundTexture(const Eigen::Vector3d& color, std::uint64_t seed,
                                   int size = 256);

// The sky over the row: `color` at the zenith lightening to a haze at the horizon (v = 1), with
// fair-weather clouds; tileable along u.
render::TextureImage SkyTexture(const Eigen::Vector3d& color, std::uint64_t seed, int width = 512,
                                int height = 256);

}  // namespace silbench::sim
