// Everything a litchi picking-bench scene says (bench: litchi), composed of the configs each
// module owns: the cluster's physics (sim), the cameras and what surrounds the cluster (sim),
// the picking stack under test (perception), how its results are scored, and what
// `silbench dataset` makes of the scene. Built and validated once by the scene loader.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silbench/bench/scene/dataset_config.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/detector_config.h"
#include "silbench/perception/picking/fruit_detector.h"
#include "silbench/perception/picking/picking_config.h"
#include "silbench/perception/stereo/box_pairing.h"
#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/orchard.h"  // OrchardConfig, and ClusterWorldConfig with it

namespace silbench::bench {

// How the picking bench scores a predicted point (the scene's picking.r1, .r2, .type_b_offset).
struct PickingScoringConfig {
  // Fault-tolerance radii around P' (paper 001 gives no values; ours).
  double r1 = 0.010;            // m, ideal ("preferred picking")
  double r2 = 0.020;            // m, maximum ("alternative picking")
  double type_b_offset = 0.10;  // type B when P' is this fraction of the box width off its mid-line
  // The fault-tolerant cut (the YOLACT paper's Figure 4): the end-effector cuts at P and picks
  // the cluster when its jaws, R1 around P, close on the main stem (anywhere between the branch
  // and the topmost fork); when they miss, force sensing says so and it shears a second time,
  // moving `second_cut_stroke` (the paper's D_end) at the angle beta from P towards P'.
  double second_cut_stroke = 0.010;  // m; R2 - R1 by default

  // ConfigError: r1, r2, type_b_offset, second_cut_stroke
  void Validate() const;
};

// `silbench preposition` (the large-FOV pre-positioning paper): the cluster detector run on both
// images, how its boxes are paired, and how a detection is matched to a true cluster for scoring
// (the scene's preposition section).
struct PrepositionConfig {
  // Defaults: red (hue 170..12 of OpenCV's 0..180) closed into one region per cluster.
  perception::DetectorConfig detector = DefaultClusterDetector();
  perception::BoxPairingConfig pairing;
  double match_iou = 0.3;  // a left box is a true cluster's when their IoU is at least this
  // The RGB-D fruit localisation (litchi_drone_rgbd_detection): the RGB-D camera (rgbd.position's
  // x and z) stands this far in front of the crown's middle, spread evenly over the views, m.
  bool rgbd = true;
  Range rgbd_distances{1.0, 3.2};

  static perception::DetectorConfig DefaultClusterDetector();
  void Validate() const;  // ConfigError: detector.*, pairing keys, match_iou
};

// `silbench fruit-track` (the YOLACT paper's §3.3, Tables 3 and 4): the RGB-D camera on a
// platform driving along the orchard row past a tree whose settled clusters sway in a breeze;
// the fruit detector runs on every frame, ByteTrack follows the fruits (the scene's
// fruit_track section).
struct FruitTrackConfig {
  double distance = 0.9;     // m, the camera in front of the crown's middle (along +y)
  double height = 1.45;      // m, the camera's height (z) above the ground
  Range span{-0.45, 0.45};   // m, the camera's x from..to, relative to the crown's middle
  double speed = 0.15;       // m/s along +x
  double fps = 15.0;         // frames per second
  double breeze = 0.01;      // N, std of the gusts on each fruit (ClusterWorld::Breeze)
  double breeze_time = 1.0;  // s, their correlation time
  // kind classical: perception::FruitDetector, ripe fruit (class 0) in the section's flat colour
  // range, half-mature (class 1) in detector.half_mature's; kind onnx: a fruit detector whose
  // class 0 is ripe and class 1 half-mature. The error model (detector.error_model) applies to
  // either.
  perception::DetectorConfig detector = DefaultFruitDetector();
  bool half_mature_enabled = true;
  perception::ClassicalDetectorConfig half_mature =
      perception::FruitDetectorConfig::DefaultHalfMature();
  // The paper's settings: track threshold 0.5, buffer 30 frames, match threshold 0.5, minimum
  // box area 10 (tracks smaller are not output).
  perception::ByteTrackConfig tracker = PaperTracker();
  double min_box_area = 10.0;  // px^2
  // Table 3: the detection score thresholds (ByteTrack's track_thresh; the SORT-like tracker
  // drops the boxes below).
  std::vector<double> score_thresholds{0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  // True fruits less visible than this (of their projected disc) are distractors: neither
  // rewarded nor punished, as MOT17 treats heavily occluded people.
  double min_visibility = 0.25;

  // The classical detector's config, the fruit split that of the picking bench (picking.fruit_*)
  // scaled for how much larger a fruit looks than on the lab's RGB-D view.
  perception::FruitDetectorConfig ClassicalFruits(const perception::FruitSplitConfig& split,
                                                  double scale) const;

  static perception::DetectorConfig DefaultFruitDetector();
  static perception::ByteTrackConfig PaperTracker();
  void Validate() const;  // ConfigError: distance, span, ..., detector.*, tracker.*
};

struct LitchiBenchConfig {
  std::uint64_t seed = 1;
  std::string source_file;
  sim::ClusterWorldConfig world;  // physics, cluster, settle
  sim::OrchardConfig orchard;     // enabled: the scene is a tree of clusters in an orchard row
  sim::LitchiRigConfig rig;       // stereo, rgbd, lighting, background_color
  perception::PickingConfig picking;
  PickingScoringConfig scoring;
  PrepositionConfig preposition;
  FruitTrackConfig fruit_track;
  DatasetConfig dataset;
  // picking.sgbm_min_disparity / sgbm_num_disparities said `auto` (the default): the range is
  // derived from the scene's depth range by ResolveDisparityRange.
  bool sgbm_min_disparity_auto = true;
  bool sgbm_num_disparities_auto = true;
  // picking.pixel_scale: `auto` (the default) or one scale for both cameras.
  bool pixel_scale_auto = true;
  double pixel_scale = 1.0;

  // Validates the sections the range depends on, then sets the auto parts of the SGBM range to
  // cover every depth a cluster can occupy (DisparityRangeFor); a range that is set must contain
  // the depths where P' can lie, else ConfigError naming the key with the depths and disparities.
  void ResolveDisparityRange();
  // Sets picking.stereo_pixel_scale and rgbd_pixel_scale: with `auto`, how much larger a fruit
  // at the cluster's anchor looks on each camera than on the reference view the pixel constants
  // are for (the default stereo camera, fx 3636 px, at 1 m: a 35 mm fruit is 127 px across);
  // else pixel_scale for both.
  // ConfigError(cluster.anchor) with `auto` when the anchor is not at least 0.05 m in front of both
  // cameras.
  void ResolvePixelScales();
  void Validate() const;  // ConfigError with the scene file's key
};

// The depths (along the stereo rig's optical axis, +y) where the scene's clusters can lie, m,
// and the disparities they give on the rig (fx * baseline / depth), px.
struct SceneDepthRange {
  double near_m = 0, far_m = 0;              // of any stem or fruit
  double point_near_m = 0, point_far_m = 0;  // of the picking point P'
  double Disparity(double depth_m) const { return fx_baseline / depth_m; }
  double fx_baseline = 0;  // px m
};
SceneDepthRange DepthRangeOf(const LitchiBenchConfig& config);

// The lab's RGB-D view distance, which picking.fruit_* pixel constants are for (the default
// scene's camera 0.6 m in front of the cluster's anchor), m.
double FruitSplitReferenceDistance();

}  // namespace silbench::bench
