// Pairing of object boxes between the two images of a rectified stereo pair, and their sub-pixel
// disparity, after shared/papers/litchi_stereo_prepositioning_large_fov_zh.txt (section 1.3):
// a sparse match instead of a dense one, for many clusters in a large view.
//
//  1. Same-row search: each left box's image patch is the template, searched in the right image
//     in the same rows only (plus `row_slack` px for the rectification's residual) and, the axes
//     being parallel, only to the left of where it is in the left image (x_right <= x_left).
//  2. The matched region is compared with the right image's own detections: it keeps the one it
//     overlaps most, and the pair is rejected when that overlap is below `min_iou` (the paper's
//     0.2) or there is none. A right box claimed by two left boxes stays with the better overlap.
//  3. Order consistency: two pairs in the same rows keep their left-to-right order in both images
//     (a flip is a mismatch at the distances the method is for); of a flipped pair of pairs the
//     less similar one is rejected.
//  4. Correction: the overlap of the matched region and the right detection is the template,
//     searched back in the left image in its rows, from its own x rightwards (x_left >= x_right);
//     a correction that lands more than `max_correction_px` from the first match is rejected
//     (ours: the paper has no such check; a repeated texture along the row misled it).
//  5. Sub-pixel: the match's similarity and its two neighbours' (one disparity less and more)
//     fix a parabola; its vertex is the disparity.
// Similarity is OpenCV's normalised cross-correlation (TM_CCOEFF_NORMED) on grey values.
#pragma once

#include <string>
#include <vector>

#include "silbench/core/image.h"
#include "silbench/perception/detection.h"

namespace silbench::perception {

struct BoxPairingConfig {
  double min_iou = 0.2;         // of the matched region with the right detection (paper: 0.2)
  double min_similarity = 0.5;  // of the best match, NCC; below it the box has no match
  int row_slack = 2;            // px above and below the template's rows searched
  int max_disparity = -1;       // px, how far left of its own x a match may be; -1: any
  int min_templates_px = 8;     // a (clipped) box or overlap narrower or lower is not matched
  // The correction's integer disparity may differ from the first match's by this much; more is a
  // match on a repeated texture, and the box is rejected.
  int max_correction_px = 32;

  void Validate() const;  // ConfigError naming the field
};

struct BoxPair {
  int left = -1, right = -1;  // indices into the left and right box lists
  Box right_region;           // the overlap of the matched region and the right detection
  Box left_region;            // where it matched in the left image (sub-pixel x)
  double disparity = 0.0;     // px, left x minus right x, sub-pixel
  double similarity = 0.0;    // NCC of the correction's match
  // The paired cluster's centre on the left image: where disparity and triangulation apply.
  double left_cx() const { return left_region.cx(); }
  double left_cy() const { return left_region.cy(); }
};

struct PairingRejection {
  int left = -1;
  std::string why;  // "no match in the right image", "overlap 0.12 < min_iou 0.2", ...
};

struct PairingResult {
  std::vector<BoxPair> pairs;  // in the order of the left boxes
  std::vector<PairingRejection> rejected;
};

// Boxes in each image's pixels; the images a non-empty RGB rectified pair of one size (not
// checked); each unpaired left box is in `rejected` with the reason.
// An invalid config is a bug: std::logic_error (RequireValid).
PairingResult PairBoxes(const ImageRgb8& left, const ImageRgb8& right,
                        const std::vector<Box>& left_boxes, const std::vector<Box>& right_boxes,
                        const BoxPairingConfig& config);

// The extremum of the parabola through (-1, s_minus), (0, s_zero), (1, s_plus), as an offset from
// 0 in [-0.5, 0.5] when s_zero is the largest of the three (a peak); 0 when the three are flat or
// s_zero is not the peak.
double ParabolaVertex(double s_minus, double s_zero, double s_plus);

}  // namespace silbench::perception
