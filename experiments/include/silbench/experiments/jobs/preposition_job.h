// `silbench preposition`: the large-FOV pre-positioning of many clusters
// (shared/papers/litchi_stereo_prepositioning_large_fov_zh.txt). Each view is a seeded orchard
// tree (the scene's orchard section) whose clusters settle under gravity; the stereo rig sees it
// from 2.5-3 m; the cluster detector (preposition.detector, classical or ONNX) runs on both
// images, the boxes are paired (perception/stereo/box_pairing.h: same rows, IoU >= 0.2, order
// consistency, correction match, parabola sub-pixel disparity), and each pair's centre is
// triangulated. Scored against the truth the way the paper's laser rangefinder measured it: the
// distance from the left camera to the cluster (here the centroid of its visible fruit surface).
// Each view also puts the RGB-D camera at its distance of preposition.rgbd_distances and locates
// the tree's fruits one by one (litchi_drone_rgbd_detection). Writes clusters.csv (one row per
// true cluster per view, and one per unmatched pair), fruits.csv, summary.json, table3.md (laid
// out like the paper's Table 3) and, with images, images/view_NNN.png.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/scene/litchi_bench_config.h"

namespace silbench::experiments {

struct PrepositionJobOptions {
  std::string out_dir;
  int views = 5;
  bool images = false;
  bool progress = false;
};

// One true cluster in one view, or (cluster -1) a pair that belongs to no true cluster.
struct PrepositionRecord {
  int view = 0;
  int cluster = -1;  // index on the view's tree; -1: a false pair
  int fruits = 0;
  bool settled = false;
  bool in_left = false, in_right = false;  // any of its fruits visible in that image
  double visible_fraction = 0.0;  // its visible fruit pixels / its fruits' projected area, left
  bool detected = false;          // a left box matched it (IoU >= match_iou)
  bool paired = false;            // that box was paired
  bool mismatched = false;  // the pair's right box is another cluster's (or none's) in the right
  double disparity = 0.0;   // px
  double pred_x = 0, pred_y = 0, pred_z = 0;  // m, world
  double true_x = 0, true_y = 0, true_z = 0;  // m, world: the visible surface's centroid
  double true_distance_m = 0.0;               // from the left camera (the laser's reading)
  double measured_distance_m = 0.0;           // from the triangulated point
  double abs_err_m = -1.0;                    // |measured - true| distance; -1 not paired
  double rel_err = -1.0;                      // abs_err_m / true_distance_m
  double err_3d_m = -1.0;                     // |predicted point - true point|
  // A pair of no true cluster (cluster -1): the cluster whose fruits most of its left box covers
  // (a fragment of an occluded cluster, split by a leaf), -1 none (a false pair).
  int on_cluster = -1;
  std::string not_paired;  // detected but not paired: why the pairing rejected its box
};

// Runs the views and returns their records; writes the outputs when out_dir is set. Throws
// InputError for bad options (and a scene without an orchard section) before anything is
// written.
// With preposition.rgbd, each view also runs the RGB-D fruit localisation (the RGB-D camera at
// that view's distance of preposition.rgbd_distances), handed back in *fruits when given.
std::vector<PrepositionRecord> RunPrepositionJob(const bench::LitchiBenchConfig& config,
                                                 const PrepositionJobOptions& options,
                                                 std::ostream& log,
                                                 bench::FruitLocalisation* fruits = nullptr);

// The summary's metrics, in its order: clusters (true clusters in the left view), detected_rate,
// paired_rate (of those in both views), mismatched_pairs, fragment_pairs, false_pairs, scored
// (correctly paired clusters), then over those: abs_err_m_{max,mean,std,median,p90},
// rel_err_{mean,max}, err_3d_m_{mean,p90}.
std::vector<std::pair<std::string, double>> PrepositionMetrics(
    const std::vector<PrepositionRecord>& records);

std::string PrepositionSummaryJson(const bench::LitchiBenchConfig& config,
                                   const std::vector<PrepositionRecord>& records,
                                   const bench::FruitLocalisation* fruits = nullptr);

}  // namespace silbench::experiments
