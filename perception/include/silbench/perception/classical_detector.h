// A classical detector for tube / trunk targets: colour segmentation in HSV (OpenCV ranges:
// H 0..180, S and V 0..255), morphological opening and closing, connected components (external
// contours), size and aspect filters, and optional depth gating with the aligned depth image.
//
// Confidence: the mean colour membership of the component's pixels (1 at the hue/saturation
// centre, falling off linearly to 0 at the range limits) times the fill of its box (component
// area / box area). Motion blur, partial views and colour drift lower it, so ByteTrack's
// high/low split has work to do.
#pragma once

#include <string>

#include "silbench/perception/detector.h"

namespace silbench::perception {

struct ClassicalDetectorConfig {
  // Colour range of the target, centred on it (defaults: the cardboard tubes of the bench scene,
  // measured at H 19, S 84 under its lights). Hue wraps when hue_min > hue_max.
  double hue_min = 8.0, hue_max = 30.0;
  double sat_min = 35.0, sat_max = 135.0;
  double val_min = 45.0, val_max = 255.0;
  int open_px = 3;   // opening kernel (removes speckle); 0 = off
  int close_px = 5;  // closing kernel (fills seams and texture); 0 = off
  double min_area_px = 150.0;
  double max_area_fraction = 0.5;  // of the image
  double min_aspect = 0.05;        // box width / height
  double max_aspect = 3.0;
  double min_score = 0.05;  // components scoring below are dropped
  // Depth gating: median valid depth inside the box must lie in [min_depth, max_depth] (m).
  bool depth_gating = false;
  double min_depth = 0.3, max_depth = 3.0;
  int class_id = 0;

  void Validate() const;  // ConfigError (core/config_error.h) naming the field
};

// The pixels within the config's HSV range (the hue wrapping through 0 when hue_min > hue_max),
// before any morphology: 255 in range, 0 out.
// std::invalid_argument for an empty or non-RGB image.
Image<std::uint8_t> ColourMask(const ImageRgb8& rgb, const ClassicalDetectorConfig& config);

// A pixel's membership of the config's colour range (OpenCV H 0..180, S and V 0..255): 0 outside
// it (hue, saturation or value); inside, sqrt(hue membership * max(saturation membership, 0.5)),
// each 1 at the centre of its range falling off linearly to 0 at its ends. The confidence of a
// component is its pixels' mean times its fill.
double ColourMembership(double hue, double sat, double val, const ClassicalDetectorConfig& config);

class ClassicalDetector final : public Detector {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit ClassicalDetector(const ClassicalDetectorConfig& config = {});
  // Boxes sorted by x0 then y0; std::invalid_argument for an empty or non-RGB frame. The depth
  // used for gating, when present, must be the rgb's size (not checked).
  std::vector<Detection> Detect(const SensorFrame& frame) const override;
  std::string Name() const override { return "classical_hsv"; }
  const ClassicalDetectorConfig& config() const { return config_; }

 private:
  ClassicalDetectorConfig config_;
};

}  // namespace silbench::perception
