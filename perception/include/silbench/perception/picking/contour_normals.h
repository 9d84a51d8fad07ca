// The fault-tolerant picking point from per-fruit instance masks
// (shared/papers/litchi_picking_point_yolact_fault_tolerance.txt). The paper gives the steps but
// few of their numbers, and some of its formulas contradict each other; this is our reading,
// each choice named in the config:
//
//  1. Occlusion completion (WHR): a fruit whose box is much lower than wide (height / width <
//     min_whr) lost its top or bottom to an occluder; one much narrower than high lost a side.
//     It is completed to the disc of its box's larger side, on the side its pixels are.
//  2. Contour normals: at every pixel of each fruit's outline (its contour, or the completed
//     disc), the outward normal of the chord between the outline points `contour_step_px` along
//     on either side. Angles from the image's +x axis with y up; the valid ones lie strictly
//     between min_angle_deg and max_angle_deg (45 and 135: the upper outline, which faces the
//     stalks).
//  3. Projection: each valid normal is extended upwards to the line `line_height` x H above
//     the cluster box's top (H its height; the paper puts P between H/2 and H above it); where
//     it meets the line is its projection.
//  4. The 9-bin histogram of the valid normals' angles (10-degree bins from 45 to 135) and the
//     Shapiro-Wilk test of the fruits' projections (per fruit the median of its normals', as the
//     paper takes one per box): normal (p >= alpha) means one convergence above the middle,
//     type A; otherwise type B (a drooping cluster whose stem is off its middle).
//  5. P: on that line, at the median of the fruits' projections (type A), or for type B at the
//     median of the projections of the normals on the side of 90 degrees most of them lean to.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "silbench/core/statistics.h"
#include "silbench/perception/onnx_segmenter.h"
#include "silbench/perception/picking/fruit_instances.h"
#include "silbench/perception/picking/picking_point.h"

namespace silbench::perception {

struct NormalsConfig {
  int contour_step_px = 3;
  double min_angle_deg = 45.0, max_angle_deg = 135.0;
  double min_whr = 0.8;  // box height / width below (or width / height): occluded
  // x H above the cluster box's top: the line P lies on (the paper: H/2 to H; 0.25 measured
  // best on the default scene, whose P' is close above the fruits)
  double line_height = 0.25;
  double alpha = 0.05;  // Shapiro-Wilk significance
  int min_normals = 8;  // fewer valid normals: no point

  void Validate() const;  // ConfigError naming the field
  // Lengths in pixels (contour_step_px) times `scale`.
  NormalsConfig Scaled(double scale) const;
};

struct ContourNormal {
  int fruit = 0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();      // px, on the outline
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // unit, image axes (y down)
  double angle_deg = 0.0;                               // from +x, y up
  double projection_x = 0.0;                            // px, where it meets the line
};

struct NormalsPickingResult {
  bool found = false;
  std::string failure;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // px
  double line_y = 0.0;                              // px, the projection line
  std::vector<ContourNormal> normals;               // the valid ones
  std::array<int, 9> histogram{};                   // of their angles, 10-degree bins from 45
  std::vector<double> fruit_projections;            // per fruit: its normals' median, px
  ShapiroWilk test;                                 // of those
  char type = 'A';
  int completed = 0;  // fruits completed for occlusion (WHR)
};

// `fruits`: the cluster's instances (SplitFruits of its mask); `cluster_box`: its box.
// `width`: the image's, in px (the instances' pixel stride). Throws nothing: !found says why.
NormalsPickingResult NormalsPickingPoint(const std::vector<FruitInstance>& fruits, int width,
                                         const PixelRect& cluster_box, const NormalsConfig& config);

// The method on an image: the cluster segmentation of the K-means method (steps 1-5), its
// region split into fruit instances (SplitFruits), then NormalsPickingPoint. PickingResult's
// type is the method's A or B.
class NormalsPicker {
 public:
  // `instances`: a segmenter's masks instead of the classical split (its instances whose centre
  // lies in the cluster's box), or null; not owned, used from Find.
  // An invalid segmentation, split or normals config is a bug: std::logic_error (RequireValid).
  NormalsPicker(const KmeansHarrisConfig& segmentation, const FruitSplitConfig& split,
                const NormalsConfig& normals, const OnnxSegmenter* instances = nullptr);
  // `rgb`: a non-empty 3-channel image (not checked); failures come back as !found.
  PickingResult Find(const ImageRgb8& rgb, NormalsPickingResult* details = nullptr) const;
  // With the image's SegmentCluster(rgb, segmentation) already made.
  PickingResult Find(const ImageRgb8& rgb, const ClusterSegmentation& seg,
                     NormalsPickingResult* details = nullptr) const;

 private:
  KmeansHarrisConfig segmentation_;
  FruitSplitConfig split_;
  NormalsConfig normals_;
  const OnnxSegmenter* instances_;
};

}  // namespace silbench::perception
