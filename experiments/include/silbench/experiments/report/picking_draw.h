// The per-cluster drawing of `silbench picking`: the left image with the picking method's steps
// (cluster box, stem ROI, Harris corners, the chosen corner, the Hough line, the picking line),
// the predicted point P (method) and the mid-line point, and the true picking point P'.
#pragma once

#include <vector>

#include "silbench/core/image.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::experiments {

// Draws on a copy of `left`, cropped around the cluster (with `margin` px) unless crop is false.
ImageRgb8 DrawPicking(const ImageRgb8& left, const perception::PickingResult& method,
                      const perception::PickingResult& midline, const sim::ClusterViewTruth& truth,
                      bool crop = true, int margin = 120);

// A detected cluster box of `silbench preposition` and what became of it.
struct PrepositionView {
  perception::Box box;  // left image
  bool paired = false;
  double measured_m = 0.0;  // distance from the pair's triangulation
  double true_m = -1.0;     // the true cluster's distance; -1: no true cluster's box
};

// The left image with the true cluster boxes (thin, cyan), the detections (yellow; green when
// paired) and each pair's measured and true distance.
ImageRgb8 DrawPreposition(const ImageRgb8& left, const std::vector<PrepositionView>& detections,
                          const std::vector<perception::Box>& truth);

}  // namespace silbench::experiments
