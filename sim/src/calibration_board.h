// The lab's calibration checkerboard (private to sim/src): its mesh and texture, the board as
// made (a bow and a print scale that the calibration's model of a flat board of exact squares
// does not know), and the poses it is held at in front of the stereo rig.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim {

// How the printed, mounted board departs from its design: the height of its bow along x and y at
// the centre (m, against its edges), and the print's scale along x and y (1: exact).
struct BoardImperfection {
  double sag_x_m = 0.0, sag_y_m = 0.0;
  double scale_x = 1.0, scale_y = 1.0;
};

// Drawn once (Gaussian: flatness_m for each bow, print_scale for each scale's departure from 1).
BoardImperfection DrawBoardImperfection(const CalibrationTargetConfig& board, std::uint64_t seed);

// (inner_cols + 1) x (inner_rows + 1) squares inside a one-square white margin, in the x-y plane
// of its frame (one unit a square of the design), facing +z, its first inner corner at (2, 2);
// a grid of quads bowed and scaled as `made` says (flat and exact for the default).
render::Asset CheckerboardAsset(const CalibrationTargetConfig& board,
                                const BoardImperfection& made);

// The board's poses (board frame -> world, scaled to squares): `poses` poses about distance_m in
// front of the rig's mid-point, their centres over a 3 x 3 pattern of the common view (as far out
// as the board still fits), tilted about its horizontal and vertical axes and turned a little in
// its plane.
std::vector<Eigen::Matrix4d> BoardPoses(const StereoRigConfig& stereo, std::uint64_t seed);

}  // namespace silbench::sim
