#include "silbench/sim/render/procedural_texture.h"

#include <algorithm>
#include <cmath>

#include "silbench/core/random.h"
#include "silbench/core/units.h"

namespace silbench::sim::render {

double Hash01(std::uint64_t h) { return static_cast<double>(Mix64(h) >> 11) * 0x1.0p-53; }

double ValueNoise(std::uint64_t seed, double u, double v, int cells) {
  const double x = u * cells, y = v * cells;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int i, int j) {
    const int a = ((i % cells) + cells) % cells, b = ((j % cells) + cells) % cells;
    return Hash01(seed ^ (static_cast<std::uint64_t>(a) * 0x9e3779b97f4a7c15ULL) ^
                  (static_cast<std::uint64_t>(b) * 0xc2b2ae3d27d4eb4fULL));
  };
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double top = at(x0, y0) + sx * (at(x0 + 1, y0) - at(x0, y0));
  const double bottom = at(x0, y0 + 1) + sx * (at(x0 + 1, y0 + 1) - at(x0, y0 + 1));
  return top + sy * (bottom - top);
}

TextureImage ProceduralTexture(std::uint64_t variant, int size) {
  TextureImage t;
  t.width = t.height = size;
  t.rgba.assign(static_cast<std::size_t>(size) * size * 4, 255);
  const std::uint64_t s = Mix64(variant);
  const int pattern = static_cast<int>(Mix64(s + 1) % 4);
  const int cells = 2 + static_cast<int>(Mix64(s + 2) % 14);
  const double contrast = 0.2 + 0.35 * Hash01(s + 3);
  const int turns = 1 + static_cast<int>(Mix64(s + 4) % 3);  // stripes: whole periods across
  const int along = static_cast<int>(Mix64(s + 5) % 5);
  const double tint = 0.12 * (Hash01(s + 6) - 0.5);  // slight colour shift between channels
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      double p = 0.0;  // 0..1
      switch (pattern) {
        case 0:  // two octaves of noise (bark, soil, foliage)
          p = 0.65 * ValueNoise(s, u, v, cells) + 0.35 * ValueNoise(s + 7, u, v, 2 * cells);
          break;
        case 1:  // stripes with noise (grain, rows)
          p = 0.5 + 0.5 * std::sin(2 * kPi * (cells * u + along * v) +
                                   2.0 * ValueNoise(s, u, v, turns + 2));
          break;
        case 2: {  // blocks (tiles, boards)
          const int i = static_cast<int>(u * cells), j = static_cast<int>(v * (cells / 2 + 1));
          p = Hash01(s ^ (static_cast<std::uint64_t>(i) << 20) ^ static_cast<std::uint64_t>(j));
          break;
        }
        default:  // speckle
          p = ValueNoise(s, u, v, 8 * cells) > 0.7 ? 1.0 : 0.3 * ValueNoise(s + 9, u, v, cells);
          break;
      }
      const double value = 1.0 - contrast * std::clamp(p, 0.0, 1.0);
      std::uint8_t* px = &t.rgba[(static_cast<std::size_t>(y) * size + x) * 4];
      for (int c = 0; c < 3; ++c) {
        const double k = value * (1.0 + (c == 0 ? tint : c == 2 ? -tint : 0.0));
        px[c] = static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * k), 115L, 255L));
      }
    }
  }
  return t;
}

void ApplyTextureVariant(std::uint64_t variant, Asset* asset) {
  if (variant == 0) return;
  asset->textures.assign(1, ProceduralTexture(variant));
  for (MeshPrimitive& p : asset->primitives) p.texture = 0;
}

}  // namespace silbench::sim::render
