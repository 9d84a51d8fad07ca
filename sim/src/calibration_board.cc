#include "calibration_board.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "silbench/core/random.h"
#include "silbench/core/units.h"

namespace silbench::sim {

BoardImperfection DrawBoardImperfection(const CalibrationTargetConfig& b, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  BoardImperfection m;
  m.sag_x_m = b.flatness_m * n01(rng);
  m.sag_y_m = b.flatness_m * n01(rng);
  m.scale_x = 1.0 + b.print_scale * n01(rng);
  m.scale_y = 1.0 + b.print_scale * n01(rng);
  return m;
}

render::Asset CheckerboardAsset(const CalibrationTargetConfig& b, const BoardImperfection& made) {
  const int w = b.inner_cols + 3, h = b.inner_rows + 3;  // squares, margin included
  constexpr int kPx = 16;                                // texture pixels per square
  render::Asset a;
  render::TextureImage t;
  t.width = w * kPx;
  t.height = h * kPx;
  t.rgba.assign(static_cast<std::size_t>(t.width) * t.height * 4, 255);
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      const int sx = x / kPx, sy = y / kPx;
      const bool inside = sx >= 1 && sx < w - 1 && sy >= 1 && sy < h - 1;
      const std::uint8_t v = inside && (sx + sy) % 2 == 0 ? 20 : 235;
      std::uint8_t* p = &t.rgba[(static_cast<std::size_t>(y) * t.width + x) * 4];
      p[0] = p[1] = p[2] = v;
    }
  }
  a.textures.push_back(std::move(t));
  render::MeshPrimitive q;
  // A flat board is one quad; a bowed one a grid of four quads per square. u along +x, v along
  // +y (texture row 0 at y = 0).
  const bool flat = made.sag_x_m == 0.0 && made.sag_y_m == 0.0;
  const int nx = flat ? 1 : 4 * w, ny = flat ? 1 : 4 * h;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double u = static_cast<double>(i) / nx, v = static_cast<double>(j) / ny;
      // The bow's height in board units (squares of the design), 0 at the edges.
      const double z = (made.sag_x_m * (1.0 - (2 * u - 1) * (2 * u - 1)) +
                        made.sag_y_m * (1.0 - (2 * v - 1) * (2 * v - 1))) /
                       b.square_m;
      q.positions.insert(q.positions.end(),
                         {static_cast<float>(u * w * made.scale_x),
                          static_cast<float>(v * h * made.scale_y), static_cast<float>(z)});
      q.normals.insert(q.normals.end(), {0.0f, 0.0f, 1.0f});
      q.uvs.insert(q.uvs.end(), {static_cast<float>(u), static_cast<float>(v)});
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const auto at = [&](int ii, int jj) {
        return static_cast<std::uint32_t>(jj * (nx + 1) + ii);
      };
      q.indices.insert(q.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j),
                                         at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  q.texture = 0;
  a.primitives.push_back(std::move(q));
  return a;
}

std::vector<Eigen::Matrix4d> BoardPoses(const StereoRigConfig& s, std::uint64_t seed) {
  const CalibrationTargetConfig& b = s.calibration;
  std::mt19937_64 rng(StreamSeed(seed, 0x626f6172 /* "boar" */));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d mid = s.position + Eigen::Vector3d(0.5 * s.baseline, 0, 0);
  const double half_w = 0.5 * s.width / s.fx * b.distance_m - 0.5 * s.baseline;
  const double half_h = 0.5 * s.height / s.fy * b.distance_m;
  const double side_w = (b.inner_cols + 3) * b.square_m, side_h = (b.inner_rows + 3) * b.square_m;
  std::vector<Eigen::Matrix4d> out;
  for (int i = 0; i < b.poses; ++i) {
    const double fx = std::max(0.0, half_w - 0.6 * side_w),
                 fz = std::max(0.0, half_h - 0.6 * side_h);
    const Eigen::Vector3d centre = mid + Eigen::Vector3d(fx * ((i % 3) - 1 + 0.3 * u(rng)),
                                                         b.distance_m * (1.0 + 0.1 * u(rng)),
                                                         fz * (((i / 3) % 3) - 1 + 0.3 * u(rng)));
    const double tilt = b.max_tilt_deg * kPi / 180.0;
    // Board frame -> world (a rotation): x to +x, y to +z, z (its face) towards the rig (-y).
    const Eigen::Matrix3d facing = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt * u(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(tilt * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix() *
                              facing;
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    X.block<3, 3>(0, 0) = R * b.square_m;
    X.block<3, 1>(0, 3) = centre - R * Eigen::Vector3d(0.5 * side_w, 0.5 * side_h, 0.0);
    out.push_back(X);
  }
  return out;
}

}  // namespace silbench::sim
