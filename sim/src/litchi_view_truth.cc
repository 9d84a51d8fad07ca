#include "litchi_view_truth.h"

#include <algorithm>

#include "silbench/core/units.h"

namespace silbench::sim {

std::vector<ClusterViewTruth> ViewTruths(const CameraModel& cam, const LitchiScene& scene,
                                         const IdImage& ids) {
  std::vector<ClusterViewTruth> out;
  int first = 1;
  for (const PosedCluster& pc : scene.clusters) {
    out.push_back(ViewTruth(cam, *pc.spec, *pc.pose, *pc.truth, first, ids));
    first += static_cast<int>(pc.pose->fruits.size());
  }
  return out;
}

ClusterViewTruth WithViewImages(const ClusterViewTruth& t, IdImage ids, DepthImage depth) {
  ClusterViewTruth out = t;
  out.ids = std::move(ids);
  out.depth = std::move(depth);
  return out;
}

ClusterViewTruth ViewTruth(const CameraModel& cam, const ClusterSpec& spec,
                           const ClusterSnapshot& pose, const ClusterTruth& truth,
                           int first_fruit_id, const IdImage& ids) {
  ClusterViewTruth v;
  v.first_fruit_id = first_fruit_id;
  const int n = static_cast<int>(pose.fruits.size());
  const CameraIntrinsics& k = cam.intrinsics;
  const Eigen::Isometry3d X_CW = cam.X_WC.inverse();
  int x0 = k.width, y0 = k.height, x1 = -1, y1 = -1;
  std::vector<int> count(pose.fruits.size(), 0);
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x) {
      const int i = static_cast<int>(ids.at(x, y)) - first_fruit_id;
      if (i < 0 || i >= n) continue;
      ++count[static_cast<std::size_t>(i)];
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  }
  v.cluster_visible = x1 >= 0;
  if (v.cluster_visible) {
    v.box_px[0] = x0;
    v.box_px[1] = y0;
    v.box_px[2] = x1 + 1;
    v.box_px[3] = y1 + 1;
  }
  const Eigen::Vector3d pc = X_CW * truth.picking_point_W;
  v.picking_depth = pc.z();
  // Through the lens when it distorts (the pinhole formula otherwise, as it always was).
  const auto project = [&](const Eigen::Vector3d& p) {
    if (k.HasDistortion()) return *cam.ProjectCamera(p, 0.0);
    return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
  };
  if (pc.z() > 0.0) {
    v.picking_px = project(pc);
    v.picking_in_image = v.picking_px.x() >= 0 && v.picking_px.y() >= 0 &&
                         v.picking_px.x() < k.width && v.picking_px.y() < k.height;
  }
  for (std::size_t i = 0; i < pose.fruits.size(); ++i) {
    FruitView f;
    f.fruit = static_cast<int>(i);
    const Eigen::Vector3d c = X_CW * pose.fruits[i].translation();
    f.centre_px = c.z() > 0.0 ? project(c) : Eigen::Vector2d(k.cx, k.cy);
    const double r_px = k.fx * 0.5 * spec.fruits[i].diameter / c.z();
    f.visible_pixels = count[i];
    f.projected_area_px = kPi * r_px * r_px;
    f.visible_fraction = std::min(1.0, count[i] / f.projected_area_px);
    v.fruits.push_back(f);
  }
  return v;
}

}  // namespace silbench::sim
