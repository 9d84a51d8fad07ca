// An empirical model of a learned detector's errors, applied to any detector's output in the
// loop (perception.detector.error_model; off by default). It stands for what a physical bench's
// detector does that the emulated one may not: boxes biased and jittered edge by edge, misses
// that grow with motion blur and at the image border (a partly visible object), false boxes.
// Everything it uses is what the camera reports: the box, the frame's exposure time, the belt
// encoder's speed and the depth image (blur length = v * exposure * fx / z, z the median depth
// inside the box). Draws come from (seed, frame index): the same run gives the same errors.
#pragma once

#include <cstdint>
#include <vector>

#include "silbench/core/sensor_frame.h"
#include "silbench/core/sim_time.h"
#include "silbench/perception/detection.h"

namespace silbench::perception {

struct DetectorErrorModelConfig {
  bool enabled = false;
  // Edge bias, outward positive: x edges in fractions of the box width, y edges of its height.
  double bias_x0 = 0.0, bias_x1 = 0.0, bias_y0 = 0.0, bias_y1 = 0.0;  // -0.5..0.5
  // Both x edges at once (a width error, no centre shift): added to bias_x0 and bias_x1.
  double bias_x = 0.0;  // -0.5..1
  // Both x edges outward by a constant in pixels (a box regression's absolute offset, the same
  // for a near and a far, a wide and a narrow object).
  double bias_px = 0.0;  // -30..30
  // The x edges' bias per pixel of blur length (a learned detector's boxes shrink, or grow, on
  // a motion-blurred object), in fractions of the box width, added to both x edges.
  double blur_bias_x = 0.0;  // -0.2..0.2
  // Confidence on a sharp object, replacing the detector's own (a learned detector's typical
  // score, the same for every object size); 0 keeps the detector's.
  double score = 0.0;  // 0..1
  // Confidence: lowered per pixel of blur length (a learned detector is less sure of a blurred
  // object) and jittered per frame (std), then clamped to 0..1. ByteTrack reads it: a box below
  // the tracker's thresholds keeps a track alive but starts none, or is dropped.
  double score_per_blur_px = 0.0;  // 0..1
  double score_noise = 0.0;        // 0..0.5
  // Confidence drift (std) correlated over `score_drift_s` seconds of capture time: a learned
  // detector sees one object with nearly the same appearance frame after frame, so its errors
  // on that object persist while it crosses the view (some objects are hard for it). The drift
  // is a smooth random function of the capture time (knots every score_drift_s, interpolated),
  // shared by the boxes of a frame.
  double score_drift = 0.0;    // 0..0.5
  double score_drift_s = 0.5;  // 0.01..10
  // Per-frame edge noise (std): a fraction of the box size plus a constant in pixels.
  double noise_x = 0.0, noise_y = 0.0;  // 0..0.5
  double noise_px = 0.0;                // 0..50
  // Miss probability: base + per pixel of blur length + when the box touches the image border.
  double miss = 0.0;              // 0..1
  double miss_per_blur_px = 0.0;  // 0..1
  double miss_at_border = 0.0;    // 0..1
  // False boxes per frame (Poisson mean), uniformly placed, sized between the two sizes (px),
  // scored uniformly between the two scores.
  double false_positives = 0.0;  // 0..20
  double false_positive_min_px = 20.0, false_positive_max_px = 120.0;
  double false_positive_min_score = 0.1, false_positive_max_score = 0.6;

  void Validate() const;  // ConfigError: bias_x0, ..., false_positive_max_score
};

// The unit-variance drift process at capture time t (seconds) for a correlation time of
// `period_s`: value noise over knots k * period_s, each an independent normal drawn from
// (seed, k), blended with smoothstep weights and renormalised to unit variance.
// period_s must be positive (not checked).
double ScoreDrift(std::uint64_t seed, double t_s, double period_s);

// Blur length in pixels that the camera's report implies for a box (0 when the frame carries no
// exposure, speed or valid depth inside the box).
double BlurLengthPx(const SensorFrame& frame, const Box& box);

// A detector's output for one frame with all the error model reads of that frame: its index
// (the draws' stream), size and each box's blur length. The loop records these, so a replay of
// a pass (silbench calibrate) applies exactly the errors the live loop would.
struct DetectedFrame {
  std::int64_t index = 0;
  SimTime t_capture = 0;
  int width = 0, height = 0;
  std::vector<Detection> detections;
  std::vector<double> blur_px;  // BlurLengthPx of each detection's box
};

// `detections` of `frame` with their blur lengths.
DetectedFrame DescribeDetections(const SensorFrame& frame, std::vector<Detection> detections);

// The detections as the modelled detector would have given them (unchanged when disabled).
// An invalid config is a bug: std::logic_error (RequireValid).
std::vector<Detection> ApplyDetectorErrors(const DetectorErrorModelConfig& config,
                                           std::uint64_t seed, const DetectedFrame& frame);
std::vector<Detection> ApplyDetectorErrors(const DetectorErrorModelConfig& config,
                                           std::uint64_t seed, const SensorFrame& frame,
                                           std::vector<Detection> detections);

}  // namespace silbench::perception
