// `silbench fruit-track`: the target-tracking evaluation of the YOLACT fault-tolerance paper
// (shared/papers/litchi_picking_point_yolact_fault_tolerance.txt, §3.3, Tables 3 and 4). Each
// sequence is a seeded orchard tree (the scene's orchard section) whose clusters settle under
// gravity and then sway in a breeze (real Bullet dynamics, frame by frame); the RGB-D camera
// drives along the row in front of it (fruit_track.distance, span, speed, fps), so fruits enter
// and leave the view and pass behind the leaves in front of them. The fruit detector
// (fruit_track.detector: classical ripe / half-mature colours split fruit by fruit, or an ONNX
// fruit detector, optionally with the learned-detector error model) runs on every frame and
// ByteTrack follows the fruits.
//
// Scored against each fruit's visible box from the id image (metrics/tracking_metrics.h,
// TrackEval's CLEAR, Identity and HOTA), fruits less visible than fruit_track.min_visibility
// being distractors:
// - Table 3: IDF1 and MOTA of ByteTrack and of a SORT-like tracker (the same Kalman filter and
//   IoU association without ByteTrack's second, low-score association: the boxes below the
//   threshold are dropped) for each detection score threshold (ByteTrack's track_thresh; a new
//   track needs 0.1 more), class-agnostic over all fruits. DeepSORT needs an appearance
//   embedding and is not emulated.
// - Table 4: ByteTrack at the scene's tracker settings (the paper's: track threshold 0.5, buffer
//   30, match threshold 0.5, minimum box area 10) run on each class's detections and scored
//   against that class's fruits: MOTA, MOTP, MT, ML for ripe and for half-mature fruit.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/litchi_bench_config.h"

namespace silbench::experiments {

struct FruitTrackJobOptions {
  std::string out_dir;
  int sequences = 3;
  bool images = false;  // images/seq_NNN/frame_FFFF.png: truth and ByteTrack's tracks
  bool progress = false;
};

struct FruitTrackSequence {
  int sequence = 0;
  std::uint64_t seed = 0;
  int frames = 0;
  int clusters = 0, settled = 0;
  int fruits = 0, ripe = 0, half_mature = 0;  // true fruits seen (visible) in some frame
  long long detections = 0;                   // boxes over the frames, after the error model
  bench::TrackingCounts byte;                 // ByteTrack at the scene's settings, all fruits
};

// One detection score threshold of Table 3.
struct FruitTrackThreshold {
  double score = 0.0;
  bench::TrackingMetrics byte, sort;
};

struct FruitTrackResult {
  std::vector<FruitTrackSequence> sequences;
  std::vector<FruitTrackThreshold> thresholds;    // Table 3, fruit_track.score_thresholds' order
  bench::TrackingMetrics all, ripe, half_mature;  // Table 4 (and all fruits at the same settings)
};

// Runs the sequences; with out_dir writes summary.json, table3.md, table4.md, thresholds.csv,
// sequences.csv, table3.png (IDF1 and MOTA against the threshold) and mot/ (TrackEval's
// MOTChallenge layout: gt/SILBENCH-fruit/seq_NNN/{gt/gt.txt, seqinfo.ini}, gt/seqmaps/
// SILBENCH-fruit.txt, trackers/SILBENCH-fruit/bytetrack/data/seq_NNN.txt at the scene's
// settings, and each sequence's detections as det/det.txt). InputError for bad options or a
// scene without an orchard section, before anything is written.
FruitTrackResult RunFruitTrackJob(const bench::LitchiBenchConfig& config,
                                  const FruitTrackJobOptions& options, std::ostream& log);

// summary.json: the scene, the settings, Table 3 and Table 4 with each row's counts.
std::string FruitTrackSummaryJson(const bench::LitchiBenchConfig& config,
                                  const FruitTrackResult& result);

// The metrics `silbench check` reads, in order: mota, idf1, hota, motp, idsw, mt_fraction,
// ml_fraction (ByteTrack, all fruits), then ripe_mota, ripe_motp, ripe_mt_fraction,
// ripe_ml_fraction and the same for half_mature, then byte_idf1_at_0.5 ... per threshold.
std::vector<std::pair<std::string, double>> FruitTrackMetrics(const FruitTrackResult& result);

}  // namespace silbench::experiments
