// The simulated conveyor bench of paper 004 §2.3 for one run: a Bullet world (private) with a
// belt that carries tube targets by friction (contact surface velocity), an encoder on the belt,
// and laser through-beam sensors sampled every physics step by ray tests.
//
// This object is the per-run state; the BenchWorldConfig it is built from is not modified. A
// fresh world per run and a fixed step make a run deterministic for a given config and seed.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/sim/physics/bench_world_config.h"

namespace silbench::sim {

struct TargetPose {
  int id = 0;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  // tube frame: origin at its centre, z up
};

// Everything the renderer needs at one instant.
struct BenchSnapshot {
  SimTime t = 0;
  double belt_position = 0.0;       // m travelled by the belt surface since t = 0
  double belt_speed = 0.0;          // m/s, true surface speed
  std::vector<TargetPose> targets;  // active targets, ascending id
};

// One output edge of a beam channel, after the sensor's response delay.
struct BeamEdge {
  SimTime t = 0;
  int beam_id = 0;    // index into BeamSensorConfig::beams
  bool high = false;  // true: the beam became blocked (output high)
};

// A change of the sensor output (high while any beam is blocked), after the response delay.
struct LaserEdge {
  SimTime t = 0;
  bool high = false;
};

// What became of a tube: waiting upstream, carried, or retired (left the belt at its end, fell
// off its side, tipped over).
enum class TargetFate { kPending, kOnBelt, kExited, kFell, kTipped };
const char* TargetFateName(TargetFate fate);  // pending, on_belt, exited, fell, tipped

// Ground truth of one tube.
struct TargetTruth {
  int id = 0;
  double diameter = 0.0;
  double height = 0.0;
  SimTime spawn_time = -1;
  SimTime retire_time = -1;  // -1 while on the belt
  TargetFate fate = TargetFate::kPending;
  // Times the leading (x + r) and trailing (x - r) surfaces crossed the beam plane; -1 if not yet.
  SimTime lead_cross_time = -1;
  SimTime trail_cross_time = -1;
};

class BenchWorld {
 public:
  // `config` must be valid (a broken invariant otherwise); `seed` draws the beam jitter, the belt
  // ripple's phase and the counted tubes' spacing jitter.
  BenchWorld(const BenchWorldConfig& config, std::uint64_t seed);
  ~BenchWorld();
  BenchWorld(const BenchWorld&) = delete;
  BenchWorld& operator=(const BenchWorld&) = delete;

  // Advances the world by one fixed step.
  void Step();
  // Steps until time() >= t.
  void AdvanceTo(SimTime t);

  SimTime time() const;
  std::int64_t step_count() const;
  SimTime step_period() const;  // nominal, ns (steps are placed at round(k * 1e9 / rate))

  BenchSnapshot Snapshot() const;
  double BeltSpeedAt(SimTime t) const;  // set-point profile incl. ramp and ripple

  // Encoder reading at the current time: speed over the last window, quantised by its counts.
  double EncoderSpeed() const;
  std::int64_t EncoderCount() const;

  // Centre of each active target.
  const std::vector<BeamEdge>& beam_edges() const;
  const std::vector<LaserEdge>& laser_edges() const;
  const std::vector<TargetTruth>& targets() const;  // every scheduled tube, in id order

  // True instantaneous linear velocity of a target (Bullet's, for diagnostics; it chatters).
  // m/s, world frame; zero for an id that is not on the belt now.
  Eigen::Vector3d TargetVelocity(int id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::sim
