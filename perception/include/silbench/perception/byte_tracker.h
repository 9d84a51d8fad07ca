// ByteTrack (Zhang et al., ECCV 2022), as used by paper 004 §2.1.2: Kalman-predicted tracks are
// matched by IoU first to high-score detections (all tracked and lost tracks), then to low-score
// detections (tracked tracks only); new tracks start only from unmatched high-score detections;
// lost tracks are kept for `track_buffer` frames.
//
// Update(detections, t) -> tracks. Time t (SimTime) sets the Kalman step in frames, so frames
// dropped upstream are predicted across. The tracker is the per-run state; its config is fixed.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/kalman_box_filter.h"

namespace silbench::perception {

// How closely to follow the reference implementation (ifzhang/ByteTrack, yolox/tracker):
// kSilbench (the default) is its algorithm made time-aware for a bench whose device drops frames;
// kReference reproduces the reference's update step point by point (docs/tracker.md).
enum class TrackerCompat { kSilbench, kReference };

struct ByteTrackConfig {
  double track_thresh = 0.5;         // high / low split of detection scores
  double low_thresh = 0.1;           // detections below are discarded
  double new_track_thresh = 0.6;     // a new track needs a score at least this (track_thresh + 0.1)
  double match_thresh = 0.8;         // first association: max cost 1 - IoU
  double second_match_thresh = 0.5;  // second association (low-score detections)
  double unconfirmed_match_thresh = 0.7;  // unconfirmed tracks vs remaining high detections
  int track_buffer = 30;                  // frames a lost track is kept (at 30 FPS)
  double frame_rate = 30.0;               // Hz: sets the Kalman step and scales the buffer
  bool fuse_score = false;  // multiply IoU by the detection score in the first association
  TrackerCompat compat = TrackerCompat::kSilbench;

  void Validate() const;  // ConfigError (core/config_error.h) naming the field
};

enum class TrackState { kTentative, kTracked, kLost, kRemoved };

struct Track {
  int id = 0;  // 1, 2, ... in creation order
  TrackState state = TrackState::kTentative;
  Box kalman_box;      // from the filter's state after this frame
  Box detection_box;   // the detection matched this frame (last matched otherwise)
  double score = 0.0;  // score of the last matched detection
  bool matched_this_frame = false;
  int hits = 0;  // frames with a matched detection
  std::int64_t start_frame = 0;
  std::int64_t last_frame = 0;  // frame of the last match
  KalmanBoxState kf;
};

class ByteTracker {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  explicit ByteTracker(const ByteTrackConfig& config = {});

  // Feeds one frame's detections; returns the tracks output for it (tracked and activated),
  // ascending id.
  // `t` is the frame's capture time; a t that does not advance counts as one frame. kReference
  // ignores t and steps one frame per call.
  std::vector<Track> Update(const std::vector<Detection>& detections, SimTime t);

  const std::vector<Track>& lost_tracks() const { return lost_; }
  std::int64_t frame_index() const { return frame_; }

 private:
  void Predict(std::vector<Track*>& tracks, double dt);
  // The unconfirmed tracks, and the tracked then the lost ones (the first association's pool).
  void Pools(std::vector<Track*>* unconfirmed, std::vector<Track*>* pool);
  std::vector<Track> UpdateReference(const std::vector<Detection>& detections);

  ByteTrackConfig config_;
  std::vector<Track> tracked_;  // tracked + tentative
  std::vector<Track> lost_;
  int next_id_ = 1;
  std::int64_t frame_ = 0;  // frame counter in nominal frames since the first update
  SimTime last_time_ = 0;
  bool started_ = false;
  std::set<int> removed_ids_;  // kReference: every track id the reference's removed list holds
};

// IoU with the +1-pixel convention of the reference's cython_bbox (x1, y1 inclusive).
double IoUPlusOne(const Box& a, const Box& b);

// Box <-> the filter's (x, y, a, h) in pixels; a box's height is taken as at least 1e-9 px.
Box BoxFromState(const KalmanBoxState& s);
Eigen::Vector4d MeasurementFromBox(const Box& b);

}  // namespace silbench::perception
