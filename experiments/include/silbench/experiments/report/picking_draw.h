// The per-cluster drawing of `silbench picking`: the left image with the K-means/Harris method's
// steps (cluster box, stem ROI, Harris corners, the chosen corner, the Hough line, the picking
// line), the point P of each method that ran, and the true picking point P'.
#pragma once

#include <vector>

#include "silbench/core/image.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::experiments {

// The methods' results on one cluster's left image; null: the method did not run.
struct PickingDrawing {
  const perception::PickingResult* kmeans_harris = nullptr;  // with its steps drawn
  const perception::PickingResult* midline = nullptr;
  const perception::PickingResult* normals = nullptr;
};

// Draws on a copy of `left`, cropped around the cluster (with `margin` px) unless crop is false:
// the K-means/Harris steps and point, the mid-line point and the normals method's point, each
// method's failure, and P'. The legend (only the methods drawn) sits in a band above the image,
// which is widened when the crop is narrower than the legend.
ImageRgb8 DrawPicking(const ImageRgb8& left, const PickingDrawing& methods,
                      const sim::ClusterViewTruth& truth, bool crop = true, int margin = 120);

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
