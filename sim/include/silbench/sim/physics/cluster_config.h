// A litchi cluster's physical description (papers 000-003 of shared/papers): the ranges a
// cluster is generated from, the wood's stiffness, and how it is left to settle. Plain aggregates
// with defaults, SI units unless the name says otherwise; ranges are sampled per cluster from its
// seed (litchi_cluster.h). Keys reported by Validate() are those of the scene file.
//
// World frame: z up; the cameras look along +y at the cluster hanging at the origin's x.
#pragma once

#include <Eigen/Core>

#include "silbench/core/config_error.h"
#include "silbench/sim/physics/physics_config.h"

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
  // Panicle: the axis goes on below the topmost fork as a rachis (rachis_length long) with this
  // many further forks along it, each with one or two lateral stalks; the fruits are shared out
  // over every stalk tip. 0 (the default) gives the lab bench's single fork.
  int rachis_forks_min = 0, rachis_forks_max = 0;
  Range rachis_length{0.03, 0.07};  // m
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
  // Each fruit is half-mature (half_mature_color, yellow-green: hue above the red fruits' 30
  // degrees) with this probability, else mature.
  double half_mature_fraction = 0.0;
  Eigen::Vector3d half_mature_color{0.72, 0.58, 0.26};
  Eigen::Vector3d stem_color{0.45, 0.41, 0.33};  // grey-brown, little saturation
  Eigen::Vector3d leaf_color{0.20, 0.42, 0.16};
  Eigen::Vector3d branch_color{0.40, 0.36, 0.30};
  double color_variation = 0.08;  // relative, per fruit / leaf

  void Validate() const;  // ConfigError: fruits_min, fruit_diameter.min, ...

  // The farthest any stem or fruit of a cluster generated from this config can lie from the
  // anchor (the longest main stem, stalk and pedicel in a line, and a whole fruit), m; leaves are
  // not counted. PickingPointReach: the farthest P' can lie from it (P' is on the main stem).
  double Reach() const;
  double PickingPointReach() const;
};

struct SettleConfig {
  double max_time = 12.0;        // s; a cluster not settled by then is reported as not settled
  double kinetic_energy = 5e-6;  // J; settled when the total, averaged over hold_time, is below
                                 // this (0.3 kg at 6 mm/s)
  double hold_time = 0.2;        // s, for this long
  double wind_force = 0.0;       // N, std of a random horizontal force on each fruit; 0 = off
  double wind_time = 1.0;        // s, correlation time of the wind
  double wind_until = 2.0;       // s; the wind stops then so that the cluster can settle
  // The bodies' linear and angular damping (Bullet's, 0..1: the fraction of velocity lost per
  // second) once the wind has stopped: dynamic relaxation. The hanging equilibrium does not
  // depend on it, only how soon it is reached (0.99: settling in a third of the simulated time
  // of the air's 0.1, P' within 0.5 mm on average; BENCHMARKS.md); the bodies keep the air's
  // 0.1 before.
  double damping = 0.99;
  // Bullet's sequential-impulse iterations per step: long chains with a heavy end converge
  // slowly, so the final hold runs `solver_iterations`; while the cluster still swings (mean
  // kinetic energy over hold_time above `refine_energy`) `coarse_iterations` do (0: the full
  // count throughout). The pose it settles in is the full solver's: over 30 clusters P' lies
  // 0.25 mm on average from where the full count throughout puts it, at 0.65x the cost
  // (BENCHMARKS.md); a fruit may come to rest on another side of its neighbour.
  int solver_iterations = 100;
  int coarse_iterations = 20;
  // The iterations per step while a breeze blows on the settled cluster (fruit-track's sway),
  // by default the final hold's. Fewer make the chains softer: with 20 the fruits sag about
  // 2 cm at once (a fifth of the physics' cost), with 50 about 5 mm (BENCHMARKS.md).
  int breeze_iterations = 100;
  double refine_energy = 2.5e-4;  // J, 50 x kinetic_energy

  // ConfigError: max_time, kinetic_energy, ..., refine_energy
  void Validate() const;
};

struct ClusterWorldConfig {
  PhysicsConfig physics;
  ClusterConfig cluster;
  SettleConfig settle;

  void Validate() const;  // physics.*, cluster.*, settle.*
};

}  // namespace silbench::sim
