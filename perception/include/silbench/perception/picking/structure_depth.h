// The depth of an image point on a litchi cluster from an RGB-D camera's aligned depth image,
// taken from the structure the point belongs to. A picking point lies on the stem above the
// fruits, often where the 4 mm stem covers no depth pixel (or where the depth camera's
// baseline loses it at the edge): the pixel there measures the background behind the cluster.
// The rule (papers 001 and the fault-tolerant picking paper use the fruits' depth plus an offset):
//   - on the fruit region: the median depth of the region's pixels in the window, plus the fruit
//     radius offset (the surface seen is a radius in front of the fruit's centre);
//   - elsewhere: the window's pixels whose depth lies within `band` of the cluster's depth (the
//     region's median plus the offset) are the stem; their median when there are any;
//   - else the cluster's depth itself.
// Background pixels never reach the result.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "silbench/core/image.h"

namespace silbench::perception {

enum class DepthSource { kNone, kFruit, kStem, kCluster };
const char* DepthSourceName(DepthSource source);  // none, fruit, stem, cluster

// No Validate(): the picking job fills it from PickingConfig, which checks those fields.
struct StructureDepthConfig {
  int window = 3;                       // px, half-size of the window read at the point
  double fruit_radius_offset = 0.0175;  // m, added to depth on the fruit region
  double band = 0.15;                   // m, how far from the cluster's depth a stem pixel may be
};

struct StructureDepth {
  bool valid = false;
  double z = 0.0;  // m, along the camera's optical axis
  DepthSource source = DepthSource::kNone;
  int support = 0;  // depth pixels the value is the median of
};

// `depth`: metres, 0 = no measurement; `region`: non-zero on the cluster's fruit region (the
// segmentation), the same size. Invalid when the region has no depth at all.
// Also invalid (not thrown) when depth and region differ in size; `px` in pixels of both.
StructureDepth DepthOnStructure(const Image<float>& depth, const Image<std::uint8_t>& region,
                                const Eigen::Vector2d& px, const StructureDepthConfig& config);

}  // namespace silbench::perception
