#include "tube_bench_truth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace silbench::sim {
namespace {

// Area of the convex hull of 2D points (Andrew's monotone chain).
double HullArea(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 3) return 0.0;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  double area = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(area);
}

// The lens image pixel of a camera-frame point. Beyond the image's corner (1.2 x its radius,
// as CameraConfig::Validate checks the lens to) the polynomial model folds back and would put
// far points inside the image: there the pinhole's pixel (outside the image too) stands in.
std::optional<Eigen::Vector2d> ProjectLens(const CameraModel& camera, double near,
                                           const Eigen::Vector3d& p_C) {
  if (!(p_C.z() > near)) return std::nullopt;
  const CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Vector2d x(p_C.x() / p_C.z(), p_C.y() / p_C.z());
  const double r_corner = std::hypot(0.5 * k.width / k.fx, 0.5 * k.height / k.fy);
  if (x.squaredNorm() <= 1.44 * r_corner * r_corner) return camera.ProjectCamera(p_C, 0.0);
  return Eigen::Vector2d(k.fx * x.x() + k.cx, k.fy * x.y() + k.cy);
}

}  // namespace

std::optional<ObjectTruth> TubeTruth(const TargetPose& p, double diameter, const Eigen::Matrix4d& M,
                                     const std::vector<Eigen::Vector3d>& mesh_points,
                                     const CameraModel& camera, double near, const IdImage& ids) {
  const CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  std::vector<Eigen::Vector2d> px;
  bool behind = false;
  for (const Eigen::Vector3d& v : mesh_points) {
    const Eigen::Vector3d p_C = X_CW * (M * v.homogeneous()).head<3>();
    const auto uv = ProjectLens(camera, near, p_C);
    if (!uv) {
      behind = true;
      break;
    }
    px.push_back(*uv);
  }
  if (behind || px.empty()) return std::nullopt;
  double x0 = px[0].x(), x1 = x0, y0 = px[0].y(), y1 = y0;
  for (const auto& q : px) {
    x0 = std::min(x0, q.x());
    x1 = std::max(x1, q.x());
    y0 = std::min(y0, q.y());
    y1 = std::max(y1, q.y());
  }
  // Pixel-edge coordinates: pixel u covers [u - 0.5, u + 0.5].
  x0 += 0.5;
  x1 += 0.5;
  y0 += 0.5;
  y1 += 0.5;
  if (x1 <= 0 || y1 <= 0 || x0 >= k.width || y0 >= k.height) return std::nullopt;
  ObjectTruth o;
  o.id = p.id;
  o.diameter = diameter;
  o.bbox_px = {std::clamp(x0, 0.0, double(k.width)), std::clamp(y0, 0.0, double(k.height)),
               std::clamp(x1, 0.0, double(k.width)), std::clamp(y1, 0.0, double(k.height))};
  o.center_W = p.X_WT.translation();
  const double area = HullArea(px);
  // Visible pixels: the silhouette lies inside the box, so only the box is scanned.
  int visible = 0;
  const int bx0 = static_cast<int>(o.bbox_px[0]), by0 = static_cast<int>(o.bbox_px[1]);
  const int bx1 = std::min(k.width, static_cast<int>(std::ceil(o.bbox_px[2])));
  const int by1 = std::min(k.height, static_cast<int>(std::ceil(o.bbox_px[3])));
  for (int y = by0; y < by1; ++y) {
    const std::uint16_t* row = &ids.data[ids.Index(0, y)];
    for (int x = bx0; x < bx1; ++x) visible += row[x] == p.id;
  }
  o.visible_pixels = visible;
  o.silhouette_area_px = area;
  o.visible_fraction = area > 0 ? std::min(1.0, visible / area) : 0.0;
  return o;
}

}  // namespace silbench::sim
