// A litchi cluster for the picking bench (papers 000-003): generated from a seed within the
// ranges of ClusterConfig, then released in a Bullet world (private) to hang and settle under
// gravity.
//
// Structure: a fruit-bearing branch (static) holds the main stem at `anchor`; the main stem, a
// chain of rigid segments, ends at the topmost fork, from which primary stalks (chains too)
// branch; every fruit hangs from a stalk tip on its own pedicel. Neighbouring segments are joined
// by angular springs with damping (rod bending stiffness ~ d^4) whose rest pose is the shape the
// cluster grew in; gravity then bends it down, further for heavier fruit. Fruits collide with
// each other and with the stems (not with the segment they hang from: the pedicel's joint); stems
// do not collide with stems, leaves with nothing.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/sim/physics/cluster_config.h"

namespace silbench::sim {

enum class StemKind { kMainStem, kStalk };

// A straight piece of stem from p0 (towards the anchor) to p1, in the grown (rest) shape.
struct StemSegment {
  int parent = -1;  // index of the segment it hangs from; -1: the branch
  StemKind kind = StemKind::kMainStem;
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1_W = Eigen::Vector3d::Zero();
  double diameter = 0.0;
};

struct FruitSpec {
  int stalk_segment = 0;  // the stalk segment whose tip (p1) the pedicel starts at
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();  // rest shape
  double diameter = 0.0;                               // m, mean of the three axes
  Eigen::Vector3d axes = Eigen::Vector3d::Ones();  // relative axis lengths (irregularity), mean 1
  double mass = 0.0;                               // kg (pedicel included)
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  bool mature = true;  // else half-mature (ClusterConfig::half_mature_fraction)
};

// A leaf: a thin blade from `base_W` along `direction_W`, fixed to the branch (an occluder).
struct LeafSpec {
  Eigen::Vector3d base_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  // unit, along the blade
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitY();     // unit, of the blade's face
  double length = 0.0, width = 0.0;
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
};

struct ClusterSpec {
  std::vector<StemSegment> segments;  // main stem first (anchor to fork), then the stalks
  int main_segments = 0;              // segments [0, main_segments) form the main stem
  std::vector<FruitSpec> fruits;
  std::vector<LeafSpec> leaves;
  Eigen::Vector3d anchor_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d branch_direction_W = Eigen::Vector3d::UnitX();  // the branch's axis (unit)
  double branch_diameter = 0.012;
  double pedicel_diameter = 0.0;                         // m
  Eigen::Vector3d stem_color = Eigen::Vector3d::Ones();  // main stem, stalks and pedicels
  Eigen::Vector3d branch_color = Eigen::Vector3d::Ones();
};

// The cluster a seed gives (pure: the same config and seed give the same spec). Fruits do not
// overlap in the grown shape.
// `config` must be valid; it is not checked here (ClusterWorld checks the spec's values).
ClusterSpec GenerateCluster(const ClusterConfig& config, std::uint64_t seed);

// The pose of everything at one instant.
struct ClusterSnapshot {
  SimTime t = 0;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;  // (p0, p1) per segment
  std::vector<Eigen::Isometry3d> fruits;      // fruit frame (centre; axes of FruitSpec::axes)
  std::vector<Eigen::Vector3d> pedicel_tops;  // where each fruit's pedicel leaves its stalk tip
};

// Ground truth of the hanging cluster at one instant (world frame).
struct ClusterTruth {
  std::vector<Eigen::Vector3d> main_stem;  // polyline: anchor, ..., topmost fork
  Eigen::Vector3d fork_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d picking_point_W = Eigen::Vector3d::Zero();  // P': picking_offset above the fork
  std::vector<Eigen::Vector3d> fruit_centres;
  std::vector<double> fruit_radii;  // m, mean radius
};

struct SettleResult {
  bool settled = false;
  SimTime time = 0;           // when it was declared settled (or the time limit)
  double kinetic_energy = 0;  // J, at that time
};

class ClusterWorld {
 public:
  // Throws std::invalid_argument for non-physical values (checked before they reach Bullet);
  // `seed` draws the wind.
  ClusterWorld(const ClusterWorldConfig& config, const ClusterSpec& spec, std::uint64_t seed);
  ~ClusterWorld();
  ClusterWorld(const ClusterWorld&) = delete;
  ClusterWorld& operator=(const ClusterWorld&) = delete;

  void Step();             // one fixed physics step
  void StepTo(SimTime t);  // steps while time() < t
  // Steps until the kinetic energy has stayed below the threshold for hold_time (wind, if any,
  // stops at wind_until), or until max_time.
  SettleResult Settle();
  // From now on a breeze blows: Ornstein-Uhlenbeck gusts of `force_std` N (horizontal, per
  // fruit, correlated over `time_s`), the air's damping back on every body and the full solver
  // iterations (a settled cluster that sways in a video). 0 N stops it (the damping stays).
  // std::invalid_argument unless force_std >= 0 and time_s > 0, both finite.
  void Breeze(double force_std, double time_s);

  SimTime time() const;
  double KineticEnergy() const;  // J, all bodies
  ClusterSnapshot Snapshot() const;
  ClusterTruth Truth() const;
  const ClusterSpec& spec() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The point `distance` above `fork` along the polyline (which runs from the anchor to the fork);
// the anchor if the polyline is shorter.
// The origin for an empty polyline.
Eigen::Vector3d PointAboveFork(const std::vector<Eigen::Vector3d>& polyline, double distance);

}  // namespace silbench::sim
