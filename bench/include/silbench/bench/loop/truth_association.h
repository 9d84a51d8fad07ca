// The ground-truth associator of the closed loop (scoring only; perception never sees it): per
// processed frame, the tracks are matched to the targets in view by IoU >= 0.5 of the track's
// Kalman box with the target's projected box (optimal assignment). Over a run it knows which
// track belongs to which target (the one matched most often) and how often a target's track id
// switched.
#pragma once

#include <map>
#include <vector>

#include "silbench/perception/byte_tracker.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::bench {

class TrackTruthAssociator {
 public:
  // One processed frame: the truth's projected boxes against the tracks' Kalman boxes, both in
  // image pixels. Throws nothing.
  void Observe(const sim::FrameTruth& truth, const std::vector<perception::Track>& tracks);

  // The track matched to `target_id` in the most frames (-1: none; ties: the lowest id).
  int TrackOf(int target_id) const;
  int IdSwitches(int target_id) const;

 private:
  std::map<int, std::map<int, int>> frames_matched_;  // target id -> track id -> frames
  std::map<int, int> last_track_;
  std::map<int, int> switches_;
};

}  // namespace silbench::bench
