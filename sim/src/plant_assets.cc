#include "plant_assets.h"

#include <cmath>

#include "silbench/core/units.h"

namespace silbench::sim {
namespace {

// The source's texture and base colour on `out`'s one primitive.
void TakeLook(const render::Asset& source, render::Asset* out) {
  render::MeshPrimitive& p = out->primitives.front();
  if (source.primitives.empty()) return;
  const render::MeshPrimitive& s = source.primitives.front();
  p.base_color = s.base_color;
  if (s.texture >= 0 && static_cast<std::size_t>(s.texture) < source.textures.size()) {
    out->textures.push_back(source.textures[static_cast<std::size_t>(s.texture)]);
    p.texture = 0;
  }
}

}  // namespace

render::Asset TwigAsset(const render::Asset& stem) {
  render::Asset a;
  a.path = "twig (six-sided, built)";
  render::MeshPrimitive p;
  constexpr int kSides = 6;
  for (int i = 0; i <= kSides; ++i) {
    const double t = 2.0 * kPi * i / kSides;
    const float c = static_cast<float>(std::cos(t)), s = static_cast<float>(std::sin(t));
    for (const float z : {-0.5f, 0.5f}) {
      p.positions.insert(p.positions.end(), {0.5f * c, 0.5f * s, z});
      p.normals.insert(p.normals.end(), {c, s, 0.0f});
      p.uvs.insert(p.uvs.end(), {static_cast<float>(i) / kSides, z + 0.5f});
    }
  }
  for (std::uint32_t i = 0; i < kSides; ++i) {
    const std::uint32_t a0 = 2 * i, a1 = a0 + 1, b0 = a0 + 2, b1 = a0 + 3;
    p.indices.insert(p.indices.end(), {a0, b0, b1, a0, b1, a1});
  }
  a.primitives.push_back(std::move(p));
  TakeLook(stem, &a);
  return a;
}

render::Asset LeafletAsset(const render::Asset& leaf) {
  render::Asset a;
  a.path = "leaflet (six triangles, built)";
  render::MeshPrimitive p;
  // The blade's outline at x = 0, 1/3, 2/3, 1: half-widths 0, 0.43, 0.43, 0 (leaf.gltf's
  // 0.5 sin(pi x), sampled).
  const float xs[4] = {0.0f, 1.0f / 3, 2.0f / 3, 1.0f};
  for (const float x : xs) {
    const float h = 0.5f * static_cast<float>(std::sin(kPi * x));
    for (const float y : {-h, h}) {
      p.positions.insert(p.positions.end(), {x, y, 0.0f});
      p.normals.insert(p.normals.end(), {0.0f, 0.0f, 1.0f});
      p.uvs.insert(p.uvs.end(), {x, y + 0.5f});
    }
  }
  for (std::uint32_t i = 0; i < 3; ++i) {
    const std::uint32_t a0 = 2 * i, a1 = a0 + 1, b0 = a0 + 2, b1 = a0 + 3;
    p.indices.insert(p.indices.end(), {a0, b0, b1, a0, b1, a1});
  }
  a.primitives.push_back(std::move(p));
  TakeLook(leaf, &a);
  return a;
}

}  // namespace silbench::sim
