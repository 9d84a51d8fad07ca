// The litchi picking bench: a fruit cluster hanging from a branch in front of a stereo rig and an
// RGB-D camera (papers 000-003 of shared/papers, rig facts in shared/reference/sensors.md). Plain
// aggregates with defaults, SI units unless the name says otherwise; ranges are sampled per
// cluster from its seed (see litchi_cluster.h).
//
// World frame: z up; the cameras look along +y at the cluster hanging at the origin's x.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "silbench/sim/scene/scene_config.h"

namespace silbench::sim {

struct ClusterConfig {
  // Where the fruit-bearing branch holds the main stem (the stem's top, fixed).
  Eigen::Vector3d anchor{0.0, 0.0, 1.40};
  int fruits_min = 3, fruits_max = 15;
  Range fruit_diameter{0.030, 0.040};  // m
  Range fruit_mass{0.0214, 0.0318};    // kg
  double fruit_irregularity = 0.06;    // relative spread of a fruit's three axes (ellipsoid)
  // Main stem: from the anchor to the topmost fork, grown at an angle from hanging straight down
  // (gravity bends it further down once released).
  Range main_stem_length{0.08, 0.14};  // m
  double main_stem_diameter = 0.004;   // m
  int main_stem_segments = 5;
  Range main_stem_tilt_deg{20.0, 55.0};  // from straight down, towards a random azimuth
  Range azimuth_deg{-180.0, 180.0};      // of the tilt, about z (0 = +x)
  // Stalks: from the topmost fork, 2..4 primary stalks, each ending in a few fruits on short
  // pedicels.
  int primary_stalks_min = 2, primary_stalks_max = 4;
  Range stalk_length{0.015, 0.035};  // m
  double stalk_diameter = 0.0025;    // m
  int stalk_segments = 2;
  Range stalk_spread_deg{20.0, 50.0};  // from the main stem's direction
  Range pedicel_length{0.005, 0.015};  // m
  double pedicel_diameter = 0.0015;    // m
  // Wood: angular stiffness (N m / rad) and damping of the joints between segments, scaled by
  // (diameter / main_stem_diameter)^4 (bending stiffness of a rod).
  double joint_stiffness = 0.5;
  double joint_damping = 0.05;
  double wood_density = 900.0;  // kg/m^3
  // The true picking point P': on the main stem, this far above the topmost fork (along it).
  double picking_offset = 0.015;  // m
  int leaves_min = 1, leaves_max = 3;
  Range leaf_length{0.06, 0.11};                  // m
  Eigen::Vector3d fruit_color{0.72, 0.16, 0.16};  // ripe litchi red
  Eigen::Vector3d stem_color{0.45, 0.41, 0.33};   // grey-brown, little saturation
  Eigen::Vector3d leaf_color{0.20, 0.42, 0.16};
  Eigen::Vector3d branch_color{0.40, 0.36, 0.30};
  double color_variation = 0.08;  // relative, per fruit / leaf
};

struct SettleConfig {
  double max_time = 12.0;        // s; a cluster not settled by then is reported as not settled
  double kinetic_energy = 5e-6;  // J; settled when the total stays below this (0.3 kg at 6 mm/s)
  double hold_time = 0.2;        // s, for this long
  double wind_force = 0.0;       // N, std of a random horizontal force on each fruit; 0 = off
  double wind_time = 1.0;        // s, correlation time of the wind
  double wind_until = 2.0;       // s; the wind stops then so that the cluster can settle
};

// A parallel, rectified stereo pair (papers 002/003): the left camera at `position`, the right
// one `baseline` to its right; both look along +y.
struct StereoRigConfig {
  Eigen::Vector3d position{-0.055, -1.0, 1.30};  // m, left camera centre
  int width = 1600, height = 1200;               // px
  double fx = 3636.0, fy = 3636.0;               // px (16 mm lens, 4.4 um pixels)
  double baseline = 0.110;                       // m
  // Calibration error of the right camera, applied to the rendered image but not to the
  // rectified calibration that matching and triangulation use.
  double error_rotation_deg = 0.0;
  double error_translation = 0.0;  // m
  double rgb_noise_std = 2.0;      // DN
};

// The D435-like RGB-D camera of papers 000/001 (intrinsics and depth noise in sensors.md).
struct LitchiRgbdConfig {
  Eigen::Vector3d position{0.0, -0.6, 1.30};
  int width = 1280, height = 720;
  double hfov_deg = 69.0;
  double rgb_noise_std = 2.0;
  DepthNoiseConfig depth{true, 0.050, 87.0, 0.08, 0.001, 0.28, 10.0, 0.05};
};

// Settings of the picking-point methods, the stereo matching and the scoring, as plain numbers
// (sim/ does not depend on perception/; experiments/ maps them; defaults match perception's).
struct PickingSettings {
  // The K-means / Harris / Hough method (perception/picking/picking_point.h).
  int histogram_smoothing = 5;
  int peak_separation = 40;
  int kmeans_iterations = 20;
  double kmeans_epsilon = 0.25;
  double min_region_area = 400.0;  // px
  double roi_width = 0.4;          // x w (paper)
  double roi_height = 0.3;         // x h (paper)
  int harris_block = 3;
  int harris_aperture = 3;
  double harris_k = 0.04;
  double harris_quality = 0.01;
  int max_corners = 200;
  double min_corner_distance = 3.0;  // px
  double circle_radius = 12.0;       // px, R
  int stem_threshold = -1;           // -1: Otsu
  double hough_rho = 1.0;
  double hough_theta_deg = 1.0;
  int hough_threshold = 15;
  double hough_min_length = 12.0;
  double hough_max_gap = 3.0;
  double canny_low = 50.0;
  double canny_high = 150.0;
  double midline_height = 0.75;  // the mid-line rule: P this many box heights above the box
  // Stereo matching (StereoSGBM) and the disparity at the point.
  int sgbm_min_disparity = 256;  // px; 256..512 is 0.78..1.56 m for the rig
  int sgbm_num_disparities = 256;
  int sgbm_block_size = 5;
  int sgbm_uniqueness_ratio = 10;
  int sgbm_p1 = 8;   // P1 = p1 * block^2 (grey images)
  int sgbm_p2 = 32;  // P2 = p2 * block^2, at most 32767
  int sgbm_disp12_max_diff = 1;
  int sgbm_speckle_window = 100;
  int sgbm_speckle_range = 2;
  int sgbm_pre_filter_cap = 63;
  std::string sgbm_mode = "sgbm_3way";
  int disparity_window = 3;  // px, half-size of the window read at the point
  double disparity_min_fraction = 0.5;
  double disparity_max_spread = 2.0;  // px
  // Scoring: fault-tolerance radii around P' (paper 001 gives no values; ours).
  double r1 = 0.010;            // m, ideal ("preferred picking")
  double r2 = 0.020;            // m, maximum ("alternative picking")
  double type_b_offset = 0.10;  // type B when P' is this fraction of the box width off its mid-line
  double fruit_radius_offset = 0.0175;  // m, added to RGB-D depth on fruit (paper 001: 3.5 cm / 2)
};

struct LitchiSceneConfig {
  std::uint64_t seed = 1;
  std::string source_file;
  std::string assets_dir;
  PhysicsConfig physics;
  ClusterConfig cluster;
  SettleConfig settle;
  StereoRigConfig stereo;
  LitchiRgbdConfig rgbd;
  LightingConfig lighting;
  Eigen::Vector3d background_color{0.78, 0.80, 0.82};  // a backdrop behind the cluster
  PickingSettings picking;
  std::vector<PropConfig> props;  // static extras (the dataset randomiser's distractors, leaves)
  // Non-zero: seeded procedural textures (render/procedural_texture.h) for the fruits and for the
  // boxes (backdrop, props); set by the dataset randomiser, no scene-file key.
  std::uint64_t fruit_texture_variant = 0;
  std::uint64_t background_texture_variant = 0;
  DatasetConfig dataset;

  // Throws ConfigError naming the first invalid field.
  void Validate() const;
};

}  // namespace silbench::sim
