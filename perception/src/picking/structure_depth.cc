#include "silbench/perception/picking/structure_depth.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silbench::perception {
namespace {

double Median(std::vector<float>* v) {
  const auto mid = v->begin() + static_cast<long>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

}  // namespace

const char* DepthSourceName(DepthSource source) {
  switch (source) {
    case DepthSource::kFruit:
      return "fruit";
    case DepthSource::kStem:
      return "stem";
    case DepthSource::kCluster:
      return "cluster";
    case DepthSource::kNone:
      break;
  }
  return "none";
}

StructureDepth DepthOnStructure(const Image<float>& depth, const Image<std::uint8_t>& region,
                                const Eigen::Vector2d& px, const StructureDepthConfig& c) {
  StructureDepth out;
  if (depth.width != region.width || depth.height != region.height) return out;
  std::vector<float> zs;
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x)
      if (region.at(x, y) != 0 && depth.at(x, y) > 0.0f) zs.push_back(depth.at(x, y));
  if (zs.empty()) return out;
  const int cluster_support = static_cast<int>(zs.size());
  const double cluster_z = Median(&zs) + c.fruit_radius_offset;

  const int cx = static_cast<int>(std::lround(px.x()));
  const int cy = static_cast<int>(std::lround(px.y()));
  const bool on_fruit =
      cx >= 0 && cy >= 0 && cx < region.width && cy < region.height && region.at(cx, cy) != 0;
  std::vector<float> window;
  for (int y = std::max(0, cy - c.window); y <= std::min(depth.height - 1, cy + c.window); ++y)
    for (int x = std::max(0, cx - c.window); x <= std::min(depth.width - 1, cx + c.window); ++x) {
      const float z = depth.at(x, y);
      if (z <= 0.0f) continue;
      if (on_fruit ? region.at(x, y) != 0 : std::abs(z - cluster_z) <= c.band) window.push_back(z);
    }
  out.valid = true;
  if (!window.empty()) {
    out.support = static_cast<int>(window.size());
    out.z = Median(&window) + (on_fruit ? c.fruit_radius_offset : 0.0);
    out.source = on_fruit ? DepthSource::kFruit : DepthSource::kStem;
  } else {
    out.support = cluster_support;
    out.z = cluster_z;
    out.source = DepthSource::kCluster;
  }
  return out;
}

}  // namespace silbench::perception
