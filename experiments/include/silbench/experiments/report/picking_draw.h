// The per-cluster drawing of `silbench picking`: the left image with the picking method's steps
// (cluster box, stem ROI, Harris corners, the chosen corner, the Hough line, the picking line),
// the predicted point P (method) and the mid-line point, and the true picking point P'.
#pragma once

#include "silbench/core/image.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::experiments {

// Draws on a copy of `left`, cropped around the cluster (with `margin` px) unless crop is false.
ImageRgb8 DrawPicking(const ImageRgb8& left, const perception::PickingResult& method,
                      const perception::PickingResult& midline, const sim::ClusterViewTruth& truth,
                      bool crop = true, int margin = 120);

}  // namespace silbench::experiments
