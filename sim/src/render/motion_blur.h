// Motion blur: a frame's colour exposure drawn as sub-frames spread over the exposure window and
// averaged. The rig poses each sub-frame's items (it steps physics and interpolates between its
// snapshots) and finds the band of rows they move in (TubeBenchRig::Impl::PlanSubframes); this
// file holds the rest: how many sub-frames an exposure needs, when each one is, and their average.
// Inputs: the renderer and the pinhole camera it draws with (near and far planes, metres), each
// sub-frame's draw list, the band of rows that differ between sub-frames, the lighting. Output:
// the average's RGB in those rows of the frame's image (8 bits, rounded), the other rows as drawn.
// Private to sim.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/sim_time.h"
#include "silbench/sim/render/renderer.h"

namespace silbench::sim::render {

// The sub-frames of an exposure [t0, t0 + exposure]: their items (the capture's own as the
// middle one when n is odd) and the band of rows their moving items and shadows stay in.
struct SubframePlan {
  std::vector<std::vector<DrawItem>> items;
  RowBand band{0, 0};
  int mid = -1;
};

// Sub-frames for an exposure of exposure_s seconds: a surface inside the box with corners
// `box_W` (world, metres) moving at up to speed_mps may move at most max_step_px in `camera`'s
// image between two of them; from 1 to max_subframes.
int BlurSubframeCount(const CameraModel& camera, const std::vector<Eigen::Vector3d>& box_W,
                      double speed_mps, double exposure_s, double max_step_px, int max_subframes);

// The time of sub-frame i of n in the exposure [t0, t0 + exposure]: the middle of its n-th.
SimTime SubframeTime(SimTime t0, SimTime exposure, int i, int n);

// What the average reuses from frame to frame (contents meaningless between calls).
struct BlurScratch {
  RenderOutput subframe;                // a sub-frame drawn over the fresh rows
  std::vector<std::uint16_t> rgba_sum;  // the band's RGBA sums
};

// Averages the sub-frames into out->rgb, which already holds the capture-time render in
// `fresh` when n is odd (it is the middle sub-frame). Only the belt and the tubes move, and
// they stay inside the band: the other sub-frames are drawn only there (rows outside it are
// the same in every sub-frame, so their average is exact). Without a middle sub-frame the
// first is drawn over all of `fresh` (the rows this frame brings up to date).
void BlurInto(Renderer& renderer, const CameraModel& camera, double near, double far,
              const SubframePlan& s, const RowBand& fresh, const Lighting& light,
              BlurScratch* scratch, RenderOutput* out);

// The fast blur's motion over the exposure (start to end, world, metres): a moving pixel of
// item id k moves with by_id[k] when k indexes it, else with `other` (the belt's surface, and
// the moving items' shadows, which travel with the belt).
struct BlurMotion {
  std::vector<Eigen::Vector3d> by_id;
  Eigen::Vector3d other = Eigen::Vector3d::Zero();
};

// The exposure's integral formed from the capture render alone, in `band`'s rows of *rgb (the
// capture's colour there on entry; `depth` and `ids` are the capture's, `static_layer` the
// renderer's static layer at the same camera and light). A pixel is moving where the capture
// differs from the static layer (a moving surface in front of it, or a moving shadow on it).
// Each moving pixel's image motion over the exposure follows from its depth and its item's
// motion (pinhole `camera`); while the exposure lasts, pixel p shows what the capture holds at
// p - s D(p) (s in [-1/2, 1/2], D the motion at p; a pixel that is still takes the motion of
// the nearest moving pixel of its row) where that is moving, else the static layer at p. Along
// rows (motion within 0.05 px of horizontal) the integral is exact over the capture's pixels
// (prefix sums); otherwise it takes samples at most 0.5 px apart. Approximate where surfaces at
// different depths pass each other (docs/error_sources.md). Deterministic, one thread.
void FastBlurInto(const CameraModel& camera, const RowBand& band, const DepthImage& depth,
                  const IdImage& ids, const RenderOutput& static_layer, const BlurMotion& motion,
                  ImageRgb8* rgb);

}  // namespace silbench::sim::render
