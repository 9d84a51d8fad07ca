// The ground truth of one tube in one tube-bench frame (ObjectTruth, tube_bench_rig.h): its box
// in the lens image (pixel-edge coordinates: pixel u covers [u - 0.5, u + 0.5]; cut to the
// image), the area of its whole projected silhouette (px^2, the hull of its projected points)
// and its visible pixels in the frame's instance ids.
// Inputs: the tube's pose and diameter (m); M, the unit tube asset's frame -> world, scaled to the
// tube; the unit mesh's points (asset frame: its vertices and, under a distorting lens, points
// along every triangle edge, whose images bow); the lens camera (distortion too) and its near
// plane (m); the lens image's instance ids. Private to sim.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/sim/physics/bench_world.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::sim {

// None when a point of the tube lies behind the near plane or its box misses the image.
std::optional<ObjectTruth> TubeTruth(const TargetPose& p, double diameter, const Eigen::Matrix4d& M,
                                     const std::vector<Eigen::Vector3d>& mesh_points,
                                     const CameraModel& camera, double near, const IdImage& ids);

}  // namespace silbench::sim
