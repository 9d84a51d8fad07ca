#include "litchi_skin.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "silbench/core/random.h"
#include "silbench/core/units.h"
#include "silbench/sim/render/procedural_texture.h"

namespace silbench::sim {
namespace {

constexpr int kSlices = 16, kStacks = 12;
// The skin's plates: 36 around and 18 from the stalk to the apex, about 3 mm each on a 35 mm
// fruit (the reference's 2-4 mm plates).
constexpr int kPlatesAround = 36, kPlatesAlong = 18;

double Smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The distance from the fruit's centre to its surface at polar angle theta from the stalk end
// and azimuth phi, for a body of about unit diameter.
double Profile(FruitShape shape, double theta, double phi) {
  const double c = std::cos(theta);
  const double dimple = std::exp(-(theta / 0.35) * (theta / 0.35));  // the sunken stalk end
  switch (shape) {
    case FruitShape::kRound:
      return 0.5 * (1.0 - 0.04 * dimple);
    case FruitShape::kOvoid:
      return 0.5 * (1.0 + 0.09 * c) * (1.0 - 0.07 * dimple);
    case FruitShape::kHeart:
    default: {
      const double shoulder = std::exp(-((theta - 0.75) / 0.35) * ((theta - 0.75) / 0.35));
      return 0.5 * (1.0 + 0.17 * c) * (1.0 - 0.12 * dimple) *
             (1.0 + 0.05 * std::cos(phi) * shoulder);  // one shoulder higher
    }
  }
}

// The plates' height at (u, v) of the skin in [0, 1]: 1 at a plate's central peak, 0 along the
// grooves between plates (the distance to the nearest of the jittered plate centres against the
// second nearest's), a little different from plate to plate.
double PlateHeight(std::uint64_t seed, double u, double v) {
  const double x = u * kPlatesAround, y = v * kPlatesAlong;
  const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
  double f1 = std::numeric_limits<double>::infinity(), f2 = f1;
  std::uint64_t peak_hash = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int i = ((cx + dx) % kPlatesAround + kPlatesAround) % kPlatesAround, j = cy + dy;
      const std::uint64_t h = Mix64(seed ^ (static_cast<std::uint64_t>(i) << 32) ^
                                    static_cast<std::uint64_t>(j + 1024));
      const double px = cx + dx + 0.15 + 0.7 * render::Hash01(h);
      const double py = cy + dy + 0.15 + 0.7 * render::Hash01(h + 1);
      const double d2 = (x - px) * (x - px) + (y - py) * (y - py);  // squared distances
      if (d2 < f1) {
        f2 = f1;
        f1 = d2;
        peak_hash = h + 2;
      } else if (d2 < f2) {
        f2 = d2;
      }
    }
  }
  const double peak = 0.7 + 0.3 * render::Hash01(peak_hash);
  return peak * std::pow(std::clamp((std::sqrt(f2) - std::sqrt(f1)) / 0.9, 0.0, 1.0), 0.7);
}

std::uint8_t Byte(double x) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * x), 0L, 255L));
}

render::TextureImage Image(int width, int height) {
  render::TextureImage t;
  t.width = width;
  t.height = height;
  t.rgba.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 255);
  return t;
}

void Put(render::TextureImage* t, int x, int y, const Eigen::Vector3d& c) {
  std::uint8_t* px = &t->rgba[(static_cast<std::size_t>(y) * t->width + x) * 4];
  for (int k = 0; k < 3; ++k) px[k] = Byte(c[k]);
}

}  // namespace

render::MeshPrimitive FruitBody(FruitShape shape) {
  render::MeshPrimitive p;
  const int cols = kSlices + 1;
  std::vector<Eigen::Vector3d> pos;
  for (int i = 0; i <= kStacks; ++i) {
    const double theta = kPi * i / kStacks;
    for (int j = 0; j <= kSlices; ++j) {
      const double phi = 2.0 * kPi * (j % kSlices) / kSlices;
      const double r = Profile(shape, theta, phi);
      pos.emplace_back(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                       r * std::cos(theta));
    }
  }
  // Centred on its bounds, width and length 1.
  Eigen::Vector3d lo = pos[0], hi = pos[0];
  for (const Eigen::Vector3d& q : pos) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  const double width = std::max(hi.x() - lo.x(), hi.y() - lo.y()), length = hi.z() - lo.z();
  for (Eigen::Vector3d& q : pos) {
    q = (q - mid).cwiseQuotient(Eigen::Vector3d(width, width, length));
  }
  // Triangles, the poles' degenerate ones left out; normals from the faces around each vertex
  // (the seam's two columns and each pole's vertices share theirs).
  std::vector<Eigen::Vector3d> normal(pos.size(), Eigen::Vector3d::Zero());
  const auto shared = [&](int i, int j) {
    if (i == 0) return 0;
    if (i == kStacks) return kStacks * cols;
    return i * cols + (j % kSlices);
  };
  for (int i = 0; i < kStacks; ++i) {
    for (int j = 0; j < kSlices; ++j) {
      const int a = i * cols + j, b = a + 1, c = a + cols, d = c + 1;
      const std::array<std::array<int, 3>, 2> tris = {{{a, c, d}, {a, d, b}}};
      for (int t = 0; t < 2; ++t) {
        if ((i == 0 && t == 1) || (i == kStacks - 1 && t == 0)) continue;
        const auto& tri = tris[static_cast<std::size_t>(t)];
        const Eigen::Vector3d n =
            (pos[static_cast<std::size_t>(tri[1])] - pos[static_cast<std::size_t>(tri[0])])
                .cross(pos[static_cast<std::size_t>(tri[2])] -
                       pos[static_cast<std::size_t>(tri[0])]);
        for (const int v : tri) {
          normal[static_cast<std::size_t>(shared(v / cols, v % cols))] += n;
        }
        for (const int v : tri) p.indices.push_back(static_cast<std::uint32_t>(v));
      }
    }
  }
  for (int i = 0; i <= kStacks; ++i) {
    for (int j = 0; j <= kSlices; ++j) {
      const std::size_t v = static_cast<std::size_t>(i * cols + j);
      Eigen::Vector3d n = normal[static_cast<std::size_t>(shared(i, j))];
      if (n.dot(pos[v]) < 0.0) n = -n;  // outward, whatever the winding
      n = n.norm() > 0.0 ? n.normalized() : Eigen::Vector3d(0, 0, i == 0 ? 1.0 : -1.0);
      for (int k = 0; k < 3; ++k) {
        p.positions.push_back(static_cast<float>(pos[v][k]));
        p.normals.push_back(static_cast<float>(n[k]));
      }
      p.uvs.push_back(static_cast<float>(j) / kSlices);
      p.uvs.push_back(static_cast<float>(i) / kStacks);
    }
  }
  return p;
}

double FruitElongation(FruitShape shape, double u) {
  switch (shape) {
    case FruitShape::kRound:
      return 1.0 + 0.05 * u;
    case FruitShape::kOvoid:
      return 1.05 + 0.15 * u;
    case FruitShape::kHeart:
    default:
      return 0.92 + 0.10 * u;
  }
}

SkinHeights::SkinHeights(std::uint64_t seed, int w, int h) : width(w), height(h) {
  values.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      values[static_cast<std::size_t>(y) * w + x] = PlateHeight(seed, (x + 0.5) / w, (y + 0.5) / h);
    }
  }
}

render::TextureImage FruitSkinRelief(const SkinHeights& heights) {
  render::TextureImage t = Image(heights.width, heights.height);
  for (int y = 0; y < heights.height; ++y) {
    for (int x = 0; x < heights.width; ++x)
      Put(&t, x, y, Eigen::Vector3d::Constant(heights.at(x, y)));
  }
  return t;
}

render::TextureImage FruitSkinColour(bool ripe, const Eigen::Vector3d& main,
                                     const Eigen::Vector3d& second, std::uint64_t seed,
                                     const SkinHeights& heights) {
  const int width = heights.width, height = heights.height;
  render::TextureImage t = Image(width, height);
  const std::uint64_t s = Mix64(seed + 0x5eed);
  const double blush_u = render::Hash01(s + 10);
  const double blush = 0.55 + 0.35 * render::Hash01(s + 11);  // how much of a side it covers
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width, v = (y + 0.5) / height;
      const double mottle =
          0.6 * render::ValueNoise(s, u, v, 5) + 0.4 * render::ValueNoise(s + 1, u, v, 11);
      double mix = 0.0;
      if (ripe) {
        mix = 0.85 * Smoothstep(0.60, 0.80, mottle);  // yellow-green patches
      } else {
        const double du = std::min(std::abs(u - blush_u), 1.0 - std::abs(u - blush_u));
        mix = blush * Smoothstep(0.34, 0.04, du) * Smoothstep(1.0, 0.35, v) *
              (0.5 + 0.5 * render::ValueNoise(s + 2, u, v, 9));  // the sun side's blush
      }
      Eigen::Vector3d c = (1.0 - mix) * main + mix * second;
      c *= 0.84 + 0.28 * render::ValueNoise(s + 3, u, v, 23);  // fine mottling
      // The plates' peaks a little darker, the grooves between them lighter.
      c *= 1.07 - 0.17 * heights.at(x, y);
      Put(&t, x, y, c);
    }
  }
  return t;
}

render::Asset LitchiFruitAsset(FruitShape shape, bool ripe, const Eigen::Vector3d& main,
                               const Eigen::Vector3d& second, std::uint64_t seed) {
  render::Asset a;
  a.path = "litchi fruit (built)";
  render::MeshPrimitive p = FruitBody(shape);
  const SkinHeights heights(seed);
  a.textures.push_back(FruitSkinColour(ripe, main, second, seed, heights));
  a.textures.push_back(FruitSkinRelief(heights));
  p.texture = 0;
  p.relief_texture = 1;
  p.relief_height = 0.6e-3f / 0.035f;  // 0.6 mm plates on a 35 mm fruit (asset units)
  p.specular = 0.10f;                  // leathery, roughness ~0.55: a weak, broad highlight
  p.shininess = 24.0f;
  a.primitives.push_back(std::move(p));
  return a;
}

render::TextureImage GroundTexture(const Eigen::Vector3d& color, std::uint64_t seed, int size) {
  render::TextureImage t = Image(size, size);
  const std::uint64_t s = Mix64(seed + 0x6a0d);
  const Eigen::Vector3d grass(0.30, 0.40, 0.16), soil = color,
                                                 litter(0.50, 0.38, 0.20);  // dry fallen leaves
  constexpr int kLeafCells = 24;  // a fallen leaf per cell at most, 8 cm apart
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const double patches =
          0.6 * render::ValueNoise(s, u, v, 4) + 0.4 * render::ValueNoise(s + 1, u, v, 9);
      Eigen::Vector3d c = soil + Smoothstep(0.35, 0.65, patches) * (grass - soil);
      c *= 0.72 + 0.28 * render::ValueNoise(s + 2, u, v, 48) +
           0.22 * render::ValueNoise(s + 3, u, v, 128);  // tufts and blades
      // Fallen leaves: an ellipse 3-6 cm long in some cells, at a random angle.
      const double gx = u * kLeafCells, gy = v * kLeafCells;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int i = ((static_cast<int>(gx) + dx) % kLeafCells + kLeafCells) % kLeafCells;
          const int j = ((static_cast<int>(gy) + dy) % kLeafCells + kLeafCells) % kLeafCells;
          const std::uint64_t h =
              Mix64(s ^ (static_cast<std::uint64_t>(i) << 20) ^ static_cast<std::uint64_t>(j));
          if (render::Hash01(h) > 0.45) continue;
          double ox = std::floor(gx) + dx + render::Hash01(h + 1) - gx;
          double oy = std::floor(gy) + dy + render::Hash01(h + 2) - gy;
          const double a = kPi * render::Hash01(h + 3);
          const double half_length = (0.015 + 0.015 * render::Hash01(h + 4)) * kLeafCells / 2.0;
          const double along = ox * std::cos(a) + oy * std::sin(a);
          const double across = -ox * std::sin(a) + oy * std::cos(a);
          if ((along / half_length) * (along / half_length) +
                  (across / (0.4 * half_length)) * (across / (0.4 * half_length)) <=
              1.0) {
            c = litter * (0.7 + 0.5 * render::Hash01(h + 5));
          }
        }
      }
      Put(&t, x, y, c);
    }
  }
  return t;
}

render::TextureImage SkyTexture(const Eigen::Vector3d& color, std::uint64_t seed, int width,
                                int height) {
  render::TextureImage t = Image(width, height);
  const std::uint64_t s = Mix64(seed + 0x5c1e);
  const Eigen::Vector3d haze = 0.5 * color + Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d cloud(0.97, 0.97, 0.98), underside(0.78, 0.80, 0.84);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width, v = (y + 0.5) / height;  // v = 0: the horizon
      Eigen::Vector3d c = haze + std::sqrt(v) * (0.9 * color - haze);
      const double n = 0.5 * render::ValueNoise(s, u, v, 8) +
                       0.3 * render::ValueNoise(s + 1, u, v, 16) +
                       0.2 * render::ValueNoise(s + 2, u, v, 32);
      const double cover = Smoothstep(0.55, 0.75, n);
      const Eigen::Vector3d cc = underside + Smoothstep(0.55, 0.9, n) * (cloud - underside);
      c += cover * (cc - c);
      Put(&t, x, y, c);
    }
  }
  return t;
}

}  // namespace silbench::sim
