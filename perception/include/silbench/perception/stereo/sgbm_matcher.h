// Stereo matching on a rectified pair (paper 002: semi-global block matching with a left-right
// check), the disparity at an image point, and triangulation with the rig's rectified
// calibration. OpenCV's StereoSGBM does the matching (3-way mode by default); it runs on a window
// of rows and columns around the region of interest, which is all the picking needs.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"

namespace silbench::perception {

// OpenCV's StereoSGBM modes: 3-way (4 stripes in parallel, the default), 5-direction, and the
// full 8-direction Hirschmuller variant.
enum class SgbmMode { kSgbm3Way, kSgbm, kHh };
const char* SgbmModeName(SgbmMode mode);  // sgbm_3way, sgbm, hh

// Field names are those of the litchi scene's `picking.sgbm_*` keys.
struct SgbmConfig {
  int min_disparity = 256;    // px; with num_disparities: the depth range searched
  int num_disparities = 256;  // px, a multiple of 16 (256..512 px is 0.78..1.56 m for the rig)
  int block_size = 5;         // px, odd
  int p1 = 8;                 // smoothness penalties per block pixel (grey input):
  int p2 = 32;                //   P1 = p1 * block^2, P2 = p2 * block^2 (<= 32767)
  int disp12_max_diff = 1;    // px, left-right check
  int uniqueness_ratio = 10;  // %
  int speckle_window = 100;   // px
  int speckle_range = 2;      // px (x16 internally)
  int pre_filter_cap = 63;
  SgbmMode mode = SgbmMode::kSgbm3Way;

  void Validate() const;  // ConfigError (core/config_error.h) naming the field
};

// Disparity in px (left image), with a negative value where there is no valid match.
struct DisparityMap {
  Image<float> disparity;
  int x0 = 0, y0 = 0;            // where the map's pixel (0, 0) is in the left image
  float At(int x, int y) const;  // left-image coordinates; -1 outside the map
};

class SgbmMatcher {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit SgbmMatcher(const SgbmConfig& config);
  // Matches rows [y0, y1) of the pair, for left-image columns [x0, x1) (the right image is read
  // from x0 - max disparity); x1 = -1 or y1 = -1 means to the image's end. Columns too close to
  // the left edge for the disparity range come back unmatched.
  // std::invalid_argument when the images differ in size; both must be 3-channel RGB (not checked).
  DisparityMap Match(const ImageRgb8& left, const ImageRgb8& right, int x0 = 0, int y0 = 0,
                     int x1 = -1, int y1 = -1) const;
  const SgbmConfig& config() const { return config_; }

 private:
  SgbmConfig config_;
};

// How the disparity at a point is read from the map (DisparityAt); field names are those of the
// litchi scene's `picking.disparity_*` keys.
struct DisparitySamplingConfig {
  int window = 3;             // px, half-size of the window read at the point
  double min_fraction = 0.5;  // of the window's pixels that must have matched
  double max_spread = 2.0;    // px, median absolute deviation allowed

  // ConfigError naming the field
  void Validate() const;
};

struct DisparitySample {
  bool valid = false;
  double disparity = 0.0;  // px, median of the valid window pixels
  int support = 0;         // valid pixels in the window
};

// The disparity at `px`: median over a (2 r + 1)^2 window; valid when at least `min_fraction` of
// the window matched and the valid values agree within `max_spread` px (median absolute
// deviation).
DisparitySample DisparityAt(const DisparityMap& map, const Eigen::Vector2d& px, int radius = 3,
                            double min_fraction = 0.5, double max_spread = 2.0);

// The world point seen at left pixel `px` with disparity `d` (> 0): Z = fx B / d.
// `baseline` in metres; returns p_W through left.X_WC. d <= 0 is not refused.
Eigen::Vector3d Triangulate(const CameraModel& left, double baseline, const Eigen::Vector2d& px,
                            double d);

}  // namespace silbench::perception
