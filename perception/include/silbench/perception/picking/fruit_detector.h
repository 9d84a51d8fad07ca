// A classical detector of single litchi fruits, by ripeness: each class's colour range (ripe red,
// half-mature yellow-green) closed into regions (ColourFruitRegions), the regions split fruit by
// fruit (SplitFruits), one box per fruit with the class id (kRipeFruit, kHalfMatureFruit). What
// the tracking experiment of shared/papers/litchi_picking_point_yolact_fault_tolerance.txt
// (§3.3) runs ByteTrack on when no ONNX fruit detector is given.
//
// Confidence: the fraction of the fruit's pixels inside the colour range (the closing and the
// hole filling add others: highlights, stalks) times its area over the disc of its box's longer
// side (capped at 1). A fruit cut by a leaf or the image border keeps its diameter on one side,
// so a whole fruit scores near 1 and a half-hidden one near 0.5: the tracker's score
// thresholds have work to do, as with a learned detector whose confidence falls with occlusion.
#pragma once

#include <string>

#include "silbench/perception/classical_detector.h"
#include "silbench/perception/detector.h"
#include "silbench/perception/picking/fruit_instances.h"

namespace silbench::perception {

inline constexpr int kRipeFruit = 0;
inline constexpr int kHalfMatureFruit = 1;

struct FruitDetectorConfig {
  // Ripe fruit (class 0): red, the hue wrapping through 0; instances whose median hue lies more
  // than split.max_hue_deg from red are dropped (IsRedFruit).
  ClassicalDetectorConfig ripe = DefaultRipe();
  // Half-mature fruit (class 1): yellow-green, more saturated than the wood and the ground.
  bool half_mature_enabled = true;
  ClassicalDetectorConfig half_mature = DefaultHalfMature();
  FruitSplitConfig split;
  // Of each colour config only the range, min_area_px (a fruit's pixels) and min_score are read.

  static ClassicalDetectorConfig DefaultRipe();
  static ClassicalDetectorConfig DefaultHalfMature();
  void Validate() const;  // ConfigError: ripe.*, half_mature.*, split keys
};

class FruitDetector final : public Detector {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit FruitDetector(const FruitDetectorConfig& config);
  // Boxes in raster order of their fruit's centre, ripe before half-mature.
  // std::invalid_argument for an empty or non-RGB frame.
  std::vector<Detection> Detect(const SensorFrame& frame) const override;
  std::string Name() const override { return "classical_fruits"; }
  const FruitDetectorConfig& config() const { return config_; }

 private:
  FruitDetectorConfig config_;
};

}  // namespace silbench::perception
