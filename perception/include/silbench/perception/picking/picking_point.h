// Picking-point methods for litchi clusters on one (left) image.
//
// KmeansHarrisPicker follows shared/papers/litchi_picking_point_kmeans_harris_sgbm.txt step by
// step: (1) the S channel of HSV; (2) K-means with two clusters initialised at the two highest
// peaks of the S histogram; (3) small regions removed by an area threshold and holes filled;
// (4) the largest connected region (the cluster) and its centroid; (5) its minimum bounding
// rectangle (w, h) and the stem ROI, 0.4 w wide and 0.3 h high, above the rectangle and centred
// on the centroid; (6) Harris corners in the ROI; (7) the circle-distance function C_i = number
// of stem pixels within R of corner i, and the corner a maximising it; (8) probabilistic Hough
// lines in the ROI above a (a line running past a counts with its part above it), the longest one's
// slope K; (9) the line through a with slope K; (10) Canny edges of the binarised stem, and the
// intersection with the smallest image y as the picking point. The paper gives no values for the
// constants; every one is configurable and the defaults are ours (docs/commands/picking.md).
//
// MidlinePicker is the simple rule the gravity effect is measured against: P on the vertical
// mid-line of the cluster box, `height_fraction` x H above its top (paper 001 puts P between
// H/2 and H from the box's top edge).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "silbench/core/image.h"
#include "silbench/perception/classical_detector.h"

namespace silbench::perception {

struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

struct KmeansHarrisConfig {
  int histogram_smoothing = 5;  // bins, moving average before finding the two peaks
  int peak_separation = 40;     // bins (of 256) between the two peaks at least
  int kmeans_iterations = 20;
  double kmeans_epsilon = 0.25;  // S levels
  double min_region_area = 400;  // px; smaller fruit-class regions are removed
  double roi_width = 0.4;        // x w
  double roi_height = 0.3;       // x h
  int harris_block = 3;
  int harris_aperture = 3;
  double harris_k = 0.04;
  double harris_quality = 0.01;  // corners above this fraction of the strongest response
  int max_corners = 200;
  double min_corner_distance = 3.0;  // px
  double circle_radius = 12.0;       // px, R of the circle-distance function
  int stem_threshold = -1;           // grey level that binarises the stem; -1: Otsu in the ROI
  double hough_rho = 1.0;            // px
  double hough_theta_deg = 1.0;
  int hough_threshold = 15;
  double hough_min_length = 12.0;  // px
  double hough_max_gap = 3.0;      // px
  double canny_low = 50.0, canny_high = 150.0;

  void Validate() const;  // ConfigError (core/config_error.h) naming the field
  // The config for an image where a fruit looks `scale` times as large as in the one the pixel
  // constants are for: lengths (circle radius, corner distance, Hough lengths and votes) times
  // scale, the area threshold times scale^2; fractions, bins and thresholds on grey levels stay.
  KmeansHarrisConfig Scaled(double scale) const;
};

struct PickingResult {
  bool found = false;
  std::string failure;                              // the step that found nothing, when !found
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // px, left image
  // What the steps found (for the per-cluster drawings).
  bool has_cluster = false;
  PixelRect cluster_box;  // minimum bounding rectangle of the largest region
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  PixelRect roi;
  std::vector<Eigen::Vector2d> corners;
  Eigen::Vector2d corner = Eigen::Vector2d::Zero();      // the chosen one (a)
  Eigen::Vector4d hough_line = Eigen::Vector4d::Zero();  // x0, y0, x1, y1 of the longest line
  double slope = 0.0;                                    // dy/dx of it (inf for vertical)
  char type = 0;  // the method's own scene type, A or B (the normals method); 0 none
};

// The cluster segmentation shared by both methods (steps 1-5).
struct ClusterSegmentation {
  bool found = false;
  Image<std::uint8_t> mask;           // 255: the largest fruit region (holes filled)
  Image<std::uint8_t> fruit_regions;  // 255: every fruit region above the area threshold (filled)
  PixelRect box;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};

// `rgb`: a non-empty 3-channel image (not checked); found is false when no region reaches
// min_region_area.
ClusterSegmentation SegmentCluster(const ImageRgb8& rgb, const KmeansHarrisConfig& config);

// The fruit regions of a colour range instead (the orchard's red, where leaves and sky defeat
// the saturation split): the in-range pixels (ColourMask), closed by 3 px, holes filled.
// std::invalid_argument for an empty or non-RGB image (ColourMask's).
Image<std::uint8_t> ColourFruitRegions(const ImageRgb8& rgb, const ClassicalDetectorConfig& colour);

class KmeansHarrisPicker {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit KmeansHarrisPicker(const KmeansHarrisConfig& config);
  // `rgb` as SegmentCluster takes it; a step that finds nothing gives !found and `failure`.
  PickingResult Find(const ImageRgb8& rgb) const;
  // With the image's SegmentCluster(rgb, config) already made (shared by the methods).
  PickingResult Find(const ImageRgb8& rgb, const ClusterSegmentation& seg) const;

 private:
  KmeansHarrisConfig config_;
};

class MidlinePicker {
 public:
  // An invalid segmentation or a height_fraction outside [0, 3] is a bug: std::logic_error.
  MidlinePicker(const KmeansHarrisConfig& segmentation, double height_fraction = 0.75);
  PickingResult Find(const ImageRgb8& rgb) const;
  PickingResult Find(const ClusterSegmentation& seg) const;

 private:
  KmeansHarrisConfig segmentation_;
  double height_fraction_;
};

}  // namespace silbench::perception
