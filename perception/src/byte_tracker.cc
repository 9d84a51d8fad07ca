#include "silbench/perception/byte_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "silbench/core/config_error.h"
#include "silbench/perception/linear_assignment.h"

namespace silbench::perception {
namespace {

std::vector<std::vector<double>> IouCost(const std::vector<Track*>& tracks,
                                         const std::vector<const Detection*>& dets, bool fuse,
                                         bool plus_one = false) {
  std::vector<std::vector<double>> c(tracks.size(), std::vector<double>(dets.size(), 1.0));
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    for (std::size_t j = 0; j < dets.size(); ++j) {
      double iou = plus_one ? IoUPlusOne(tracks[i]->kalman_box, dets[j]->box)
                            : IoU(tracks[i]->kalman_box, dets[j]->box);
      if (fuse) iou *= dets[j]->score;
      c[i][j] = 1.0 - iou;
    }
  }
  return c;
}

void Apply(Track* t, const Detection& d, std::int64_t frame) {
  KalmanBoxFilter::Update(&t->kf, MeasurementFromBox(d.box));
  t->kalman_box = BoxFromState(t->kf);
  t->detection_box = d.box;
  t->score = d.score;
  t->matched_this_frame = true;
  t->state = TrackState::kTracked;
  t->last_frame = frame;
  ++t->hits;
}

Track Born(const Detection& d, int id, std::int64_t frame) {
  Track tr;
  tr.id = id;
  tr.kf = KalmanBoxFilter::Initiate(MeasurementFromBox(d.box));
  tr.kalman_box = BoxFromState(tr.kf);
  tr.detection_box = d.box;
  tr.score = d.score;
  tr.matched_this_frame = true;
  tr.hits = 1;
  tr.start_frame = frame;
  tr.last_frame = frame;
  tr.state = frame == 1 ? TrackState::kTracked : TrackState::kTentative;
  return tr;
}

// The reference's score split: strictly above track_thresh is high, strictly between the two
// thresholds low.
void SplitByScoreReference(const std::vector<Detection>& detections, const ByteTrackConfig& config,
                           std::vector<const Detection*>* high,
                           std::vector<const Detection*>* low) {
  for (const Detection& d : detections) {
    if (d.score > config.track_thresh)
      high->push_back(&d);
    else if (d.score > config.low_thresh && d.score < config.track_thresh)
      low->push_back(&d);
  }
}

// The reference's ageing: a lost track more than max_lost frames old is removed (its id joins
// removed_now) but stays in the list this frame.
void AgeLostReference(std::int64_t frame, std::int64_t max_lost, std::vector<Track>* lost,
                      std::vector<int>* removed_now) {
  for (Track& tr : *lost) {
    if (frame - tr.last_frame > max_lost) {
      tr.state = TrackState::kRemoved;
      removed_now->push_back(tr.id);
    }
  }
}

// tracked: the tracked ones in order, the newborns, the lost ones found again; their ids into
// *in_tracked.
std::vector<Track> NextTrackedReference(const std::vector<Track>& tracked,
                                        const std::vector<Track>& born,
                                        const std::vector<Track>& lost, std::set<int>* in_tracked) {
  std::vector<Track> next_tracked;
  for (const Track& tr : tracked) {
    if (tr.state == TrackState::kTracked) next_tracked.push_back(tr);
  }
  for (const Track& tr : born) next_tracked.push_back(tr);
  for (const Track& tr : next_tracked) in_tracked->insert(tr.id);
  for (const Track& tr : lost) {
    if (tr.state == TrackState::kTracked && !in_tracked->count(tr.id)) {
      next_tracked.push_back(tr);
      in_tracked->insert(tr.id);
    }
  }
  return next_tracked;
}

// lost: the old lost ones not found again, then the newly lost, less every id removed before
// this frame; this frame's removals join the removed ids afterwards.
std::vector<Track> NextLostReference(const std::vector<Track>& tracked,
                                     const std::vector<Track>& lost,
                                     const std::vector<int>& newly_lost,
                                     const std::set<int>& in_tracked,
                                     const std::set<int>& removed_ids) {
  std::vector<Track> next_lost;
  for (const Track& tr : lost) {
    if (!in_tracked.count(tr.id) && !removed_ids.count(tr.id)) next_lost.push_back(tr);
  }
  for (int id : newly_lost) {
    for (const Track& tr : tracked) {
      if (tr.id == id && !removed_ids.count(id)) next_lost.push_back(tr);
    }
  }
  return next_lost;
}

// Duplicates, pair by pair on the lists as they are: the younger goes, the tracked one on a tie.
// The survivors become *tracked and *lost.
void DropDuplicatesReference(const std::vector<Track>& next_tracked,
                             const std::vector<Track>& next_lost, std::vector<Track>* tracked,
                             std::vector<Track>* lost) {
  std::vector<bool> drop_a(next_tracked.size(), false), drop_b(next_lost.size(), false);
  for (std::size_t p = 0; p < next_tracked.size(); ++p) {
    for (std::size_t q = 0; q < next_lost.size(); ++q) {
      if (1.0 - IoUPlusOne(next_tracked[p].kalman_box, next_lost[q].kalman_box) >= 0.15) continue;
      const std::int64_t age_p = next_tracked[p].last_frame - next_tracked[p].start_frame;
      const std::int64_t age_q = next_lost[q].last_frame - next_lost[q].start_frame;
      if (age_p > age_q)
        drop_b[q] = true;
      else
        drop_a[p] = true;
    }
  }
  tracked->clear();
  lost->clear();
  for (std::size_t p = 0; p < next_tracked.size(); ++p) {
    if (!drop_a[p]) tracked->push_back(next_tracked[p]);
  }
  for (std::size_t q = 0; q < next_lost.size(); ++q) {
    if (!drop_b[q]) lost->push_back(next_lost[q]);
  }
}

// The tracks of state kTracked, by id.
std::vector<Track> ActiveById(const std::vector<Track>& tracks) {
  std::vector<Track> out;
  for (const Track& tr : tracks) {
    if (tr.state == TrackState::kTracked) out.push_back(tr);
  }
  std::sort(out.begin(), out.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  return out;
}

}  // namespace

double IoUPlusOne(const Box& a, const Box& b) {
  const double iw = std::min(a.x1, b.x1) - std::max(a.x0, b.x0) + 1.0;
  if (!(iw > 0.0)) return 0.0;
  const double ih = std::min(a.y1, b.y1) - std::max(a.y0, b.y0) + 1.0;
  if (!(ih > 0.0)) return 0.0;
  const double area_a = (a.x1 - a.x0 + 1.0) * (a.y1 - a.y0 + 1.0);
  const double area_b = (b.x1 - b.x0 + 1.0) * (b.y1 - b.y0 + 1.0);
  return iw * ih / (area_a + area_b - iw * ih);
}

Box BoxFromState(const KalmanBoxState& s) {
  const double x = s.mean[0], y = s.mean[1], a = s.mean[2], h = s.mean[3];
  const double w = a * h;
  return Box{x - 0.5 * w, y - 0.5 * h, x + 0.5 * w, y + 0.5 * h};
}

Eigen::Vector4d MeasurementFromBox(const Box& b) {
  return Eigen::Vector4d(b.cx(), b.cy(), b.width() / std::max(b.height(), 1e-9), b.height());
}

void ByteTrackConfig::Validate() const {
  using check::InRange;
  InRange("track_thresh", track_thresh, 0.0, 1.0);
  InRange("low_thresh", low_thresh, 0.0, track_thresh);
  InRange("new_track_thresh", new_track_thresh, 0.0, 1.0);
  InRange("match_thresh", match_thresh, 0.0, 1.0);
  InRange("second_match_thresh", second_match_thresh, 0.0, 1.0);
  InRange("unconfirmed_match_thresh", unconfirmed_match_thresh, 0.0, 1.0);
  InRange("track_buffer", track_buffer, 1, 100000);
  check::Positive("frame_rate", frame_rate, 10000.0);
}

ByteTracker::ByteTracker(const ByteTrackConfig& config)
    : config_(RequireValid(config, "ByteTrackConfig")) {}

void ByteTracker::Predict(std::vector<Track*>& tracks, double dt) {
  for (Track* t : tracks) {
    // A lost track's height velocity is frozen as in ByteTrack (mean[7] = 0 when not tracked).
    if (t->state != TrackState::kTracked) t->kf.mean[7] = 0.0;
    KalmanBoxFilter::Predict(&t->kf, dt);
    t->kalman_box = BoxFromState(t->kf);
  }
}

void ByteTracker::Pools(std::vector<Track*>* unconfirmed, std::vector<Track*>* pool) {
  for (Track& tr : tracked_) {
    tr.matched_this_frame = false;
    (tr.state == TrackState::kTentative ? unconfirmed : pool)->push_back(&tr);
  }
  for (Track& tr : lost_) {
    tr.matched_this_frame = false;
    pool->push_back(&tr);
  }
}

std::vector<Track> ByteTracker::Update(const std::vector<Detection>& detections, SimTime t) {
  if (config_.compat == TrackerCompat::kReference) return UpdateReference(detections);
  // Frames elapsed since the last update (1 at the nominal rate, more after dropped frames).
  double dt = 1.0;
  if (started_) {
    dt = std::max(1.0, std::round(SimTimeToSeconds(t - last_time_) * config_.frame_rate));
  }
  frame_ += started_ ? static_cast<std::int64_t>(dt) : 1;
  started_ = true;
  last_time_ = t;

  std::vector<const Detection*> high, low;
  for (const Detection& d : detections) {
    if (d.score >= config_.track_thresh)
      high.push_back(&d);
    else if (d.score > config_.low_thresh)
      low.push_back(&d);
  }

  // First association: tracked and lost tracks against high-score detections.
  std::vector<Track*> unconfirmed, pool;
  Pools(&unconfirmed, &pool);
  Predict(pool, dt);
  Predict(unconfirmed, dt);

  const Assignment first = SolveAssignment(IouCost(pool, high, config_.fuse_score),
                                           static_cast<int>(high.size()), config_.match_thresh);
  for (const auto& [r, c] : first.matches) Apply(pool[r], *high[c], frame_);

  // Second association: remaining *tracked* tracks against low-score detections.
  std::vector<Track*> remaining;
  for (int r : first.unmatched_rows) {
    if (pool[r]->state == TrackState::kTracked) remaining.push_back(pool[r]);
  }
  const Assignment second = SolveAssignment(
      IouCost(remaining, low, false), static_cast<int>(low.size()), config_.second_match_thresh);
  for (const auto& [r, c] : second.matches) Apply(remaining[r], *low[c], frame_);
  for (int r : second.unmatched_rows) remaining[r]->state = TrackState::kLost;

  // Unconfirmed tracks against the high detections left over.
  std::vector<const Detection*> left_high;
  for (int c : first.unmatched_cols) left_high.push_back(high[c]);
  const Assignment third =
      SolveAssignment(IouCost(unconfirmed, left_high, config_.fuse_score),
                      static_cast<int>(left_high.size()), config_.unconfirmed_match_thresh);
  for (const auto& [r, c] : third.matches) Apply(unconfirmed[r], *left_high[c], frame_);
  for (int r : third.unmatched_rows) unconfirmed[r]->state = TrackState::kRemoved;

  // New tracks from unmatched high detections; active at once on the first frame.
  std::vector<Track> born;
  for (int c : third.unmatched_cols) {
    const Detection& d = *left_high[c];
    if (d.score < config_.new_track_thresh) continue;
    born.push_back(Born(d, next_id_++, frame_));
  }

  // Re-sort the pools: tracked (incl. re-found lost ones) and tentative stay, lost go to lost_.
  const double max_lost = std::ceil(config_.frame_rate / 30.0 * config_.track_buffer);
  std::vector<Track> next_tracked, next_lost;
  auto route = [&](Track& tr) {
    if (tr.state == TrackState::kTracked || tr.state == TrackState::kTentative) {
      next_tracked.push_back(tr);
    } else if (tr.state == TrackState::kLost) {
      if (static_cast<double>(frame_ - tr.last_frame) <= max_lost) next_lost.push_back(tr);
    }
  };
  for (Track& tr : tracked_) route(tr);
  for (Track& tr : lost_) route(tr);
  for (Track& tr : born) next_tracked.push_back(tr);

  // Duplicates between tracked and lost (IoU > 0.85): keep the older track.
  for (Track& a : next_tracked) {
    if (a.state != TrackState::kTracked) continue;
    for (Track& b : next_lost) {
      if (b.state == TrackState::kRemoved) continue;
      if (1.0 - IoU(a.kalman_box, b.kalman_box) < 0.15) {
        if (a.last_frame - a.start_frame >= b.last_frame - b.start_frame)
          b.state = TrackState::kRemoved;
        else
          a.state = TrackState::kRemoved;
      }
    }
  }
  auto removed = [](const Track& tr) { return tr.state == TrackState::kRemoved; };
  next_tracked.erase(std::remove_if(next_tracked.begin(), next_tracked.end(), removed),
                     next_tracked.end());
  next_lost.erase(std::remove_if(next_lost.begin(), next_lost.end(), removed), next_lost.end());
  auto by_id = [](const Track& a, const Track& b) { return a.id < b.id; };
  std::sort(next_tracked.begin(), next_tracked.end(), by_id);
  std::sort(next_lost.begin(), next_lost.end(), by_id);
  tracked_ = std::move(next_tracked);
  lost_ = std::move(next_lost);

  std::vector<Track> out;
  for (const Track& tr : tracked_) {
    if (tr.state == TrackState::kTracked) out.push_back(tr);
  }
  return out;
}

// The reference's update step (docs/tracker.md lists each point against the default mode): one
// Kalman step and one frame per call whatever the time; strict score thresholds; unconfirmed
// tracks not predicted; +1-pixel IoU; the lost buffer int(frame_rate / 30 * track_buffer); a
// track removed for age stays in the lost list one more frame (it can be found again, but its id
// then stays removed: the next time it is lost it is dropped at once); duplicates decided pair by
// pair, the tracked one dropped on a tie; the lists kept in the reference's order.
std::vector<Track> ByteTracker::UpdateReference(const std::vector<Detection>& detections) {
  ++frame_;
  started_ = true;
  std::vector<const Detection*> high, low;
  SplitByScoreReference(detections, config_, &high, &low);
  std::vector<Track*> unconfirmed, pool;
  Pools(&unconfirmed, &pool);
  Predict(pool, 1.0);  // the unconfirmed are not predicted

  const Assignment first = SolveAssignment(IouCost(pool, high, config_.fuse_score, true),
                                           static_cast<int>(high.size()), config_.match_thresh);
  for (const auto& [r, c] : first.matches) Apply(pool[r], *high[c], frame_);
  std::vector<Track*> remaining;
  for (int r : first.unmatched_rows) {
    if (pool[r]->state == TrackState::kTracked) remaining.push_back(pool[r]);
  }
  const Assignment second =
      SolveAssignment(IouCost(remaining, low, false, true), static_cast<int>(low.size()),
                      config_.second_match_thresh);
  for (const auto& [r, c] : second.matches) Apply(remaining[r], *low[c], frame_);
  std::vector<int> newly_lost;
  for (int r : second.unmatched_rows) {
    remaining[r]->state = TrackState::kLost;
    newly_lost.push_back(remaining[r]->id);
  }
  std::vector<const Detection*> left_high;
  for (int c : first.unmatched_cols) left_high.push_back(high[c]);
  const Assignment third =
      SolveAssignment(IouCost(unconfirmed, left_high, config_.fuse_score, true),
                      static_cast<int>(left_high.size()), config_.unconfirmed_match_thresh);
  for (const auto& [r, c] : third.matches) Apply(unconfirmed[r], *left_high[c], frame_);
  std::vector<int> removed_now;
  for (int r : third.unmatched_rows) {
    unconfirmed[r]->state = TrackState::kRemoved;
    removed_now.push_back(unconfirmed[r]->id);
  }
  std::vector<Track> born;
  for (int c : third.unmatched_cols) {
    const Detection& d = *left_high[c];
    if (d.score < config_.new_track_thresh) continue;
    born.push_back(Born(d, next_id_++, frame_));
  }
  // Age the lost list as it was (newly lost tracks are not aged this frame).
  const auto max_lost = static_cast<std::int64_t>(config_.frame_rate / 30.0 * config_.track_buffer);
  AgeLostReference(frame_, max_lost, &lost_, &removed_now);
  std::set<int> in_tracked;
  const std::vector<Track> next_tracked = NextTrackedReference(tracked_, born, lost_, &in_tracked);
  const std::vector<Track> next_lost =
      NextLostReference(tracked_, lost_, newly_lost, in_tracked, removed_ids_);
  removed_ids_.insert(removed_now.begin(), removed_now.end());
  DropDuplicatesReference(next_tracked, next_lost, &tracked_, &lost_);
  return ActiveById(tracked_);
}

}  // namespace silbench::perception
