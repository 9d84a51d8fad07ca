// How good a tracker is against ground-truth boxes, as TrackEval defines it (its MOTChallenge
// 2D box benchmark): CLEAR (MOTA, MOTP, ID switches, MT/PT/ML, Frag), Identity (IDF1, IDP,
// IDR) and HOTA (DetA, AssA, LocA and their recall/precision parts, each the mean over the 19
// localisation thresholds alpha = 0.05, 0.10, ... 0.95). Similarity is box IoU; CLEAR and
// Identity match at IoU >= 0.5.
//
// Truth marked `distractor` is removed before scoring, together with the tracker boxes matched
// to it (IoU >= 0.5, one-to-one, maximum total IoU), as TrackEval's MOT17 preprocessing treats
// its distractor classes: such objects (too little of them visible) are neither rewarded nor
// punished. Sequences combine as TrackEval's COMBINED_SEQ does (counts summed, AssA weighted by
// each sequence's matches). Ground truth reaches only this scorer.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "silbench/core/config_error.h"
#include "silbench/perception/detection.h"

namespace silbench::bench {

struct MotBox {
  int id = 0;
  perception::Box box;
  bool distractor = false;  // truth only
  double score = 1.0;       // tracks: the track's score (written to files, not scored)
  double visibility = 1.0;  // truth: the visible fraction (written to files, not scored)
};

// Which true targets the tracker scoring marks as distractors: too little of them visible (the
// visible share of the full projected silhouette, the part outside the image counting as hidden,
// below min_visible_fraction, or fewer visible pixels than min_visible_pixels). A tube scene's
// `scoring:` section; the defaults are the dataset labels' (dataset.min_visible_*).
struct DistractorThresholds {
  double min_visible_fraction = 0.1;  // [0, 1]
  int min_visible_pixels = 16;        // [1, 2^24]

  void Validate() const;  // ConfigError: min_visible_fraction, min_visible_pixels
  bool IsDistractor(double visible_fraction, int visible_pixels) const {
    return visible_fraction < min_visible_fraction || visible_pixels < min_visible_pixels;
  }
};

struct MotFrame {
  std::vector<MotBox> truth;
  std::vector<MotBox> tracks;
};
using MotSequence = std::vector<MotFrame>;  // one per timestep, in order

// Boxes by frame number, as MOTChallenge files hold them.
using MotFrameBoxes = std::map<std::int64_t, std::vector<MotBox>>;
// The frames that have truth or tracks, in order, as one sequence to score (a frame with
// neither changes no metric).
MotSequence MotSequenceOf(const MotFrameBoxes& truth, const MotFrameBoxes& tracks);

inline constexpr int kHotaAlphas = 19;

// Per-sequence counts from which every metric follows (summed over sequences).
struct TrackingCounts {
  int frames = 0;
  int gt_dets = 0, tracker_dets = 0, gt_ids = 0, tracker_ids = 0;
  int clear_tp = 0, clear_fn = 0, clear_fp = 0, idsw = 0, mt = 0, pt = 0, ml = 0, frag = 0;
  double motp_sum = 0.0;
  int idtp = 0, idfn = 0, idfp = 0;
  std::array<double, kHotaAlphas> hota_tp{}, hota_fn{}, hota_fp{};
  std::array<double, kHotaAlphas> loca_sum{};
  // AssA, AssRe, AssPr times HOTA_TP (so sequences add up).
  std::array<double, kHotaAlphas> assa_sum{}, assre_sum{}, asspr_sum{};
};

struct TrackingMetrics {
  TrackingCounts counts;
  double mota = 0.0, motp = 0.0, moda = 0.0, clear_recall = 0.0, clear_precision = 0.0;
  double idf1 = 0.0, idp = 0.0, idr = 0.0;
  double hota = 0.0, deta = 0.0, assa = 0.0, loca = 0.0;
  double detre = 0.0, detpr = 0.0, assre = 0.0, asspr = 0.0;
};

TrackingCounts CountTracking(const MotSequence& sequence);
TrackingMetrics TrackingMetricsOf(const std::vector<TrackingCounts>& sequences);
inline TrackingMetrics EvaluateTracking(const MotSequence& sequence) {
  return TrackingMetricsOf({CountTracking(sequence)});
}

}  // namespace silbench::bench
