// `silbench evaluate`: how good the scene's detector is on a dataset split, and the scene's
// tracker on its sequences. The detector sees each image's pixels only (and, with depth gating,
// its depth); the split's COCO annotations score it (metrics/detection_metrics.h: precision,
// recall, AP50, AP75, AP50-95, overall and per visibility bucket). For the tube bench's
// MOTChallenge sequences of the split, the detections become det.txt, the tracker runs on them
// at the sequence's frame rate and the tracks are scored against gt.txt (CLEAR, Identity, HOTA).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "silbench/bench/metrics/detection_metrics.h"
#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct EvaluateOptions {
  std::string dataset;  // the folder `silbench dataset` wrote
  std::string split = "val";
  std::string out_dir;
  bool tracking = true;  // the MOTChallenge sequences too
  // Visibility bucket edges inside (0, 1): truth whose visible fraction is in [e_i, e_i+1)
  // forms bucket i (the last one includes 1).
  std::vector<double> buckets = {0.25, 0.5, 0.75};
  bool progress = false;
};

struct VisibilityBucket {
  double lo = 0.0, hi = 1.0;
  bench::DetectionMetrics metrics;  // the other buckets' truth ignored
};

struct EvaluateOutcome {
  bench::DetectionMetrics detection;
  std::vector<VisibilityBucket> buckets;
  int sequences = 0;
  bench::TrackingMetrics tracking;  // all sequences combined (TrackEval's COMBINED_SEQ)
};

// Writes DIR/metrics.json, DIR/detections_coco.json (COCO results: image_id, category_id,
// bbox, score; pycocotools' loadRes reads it), DIR/pr.png and, with tracking,
// DIR/mot/SILBENCH-SPLIT/SEQ/det/det.txt and DIR/mot/trackers/SILBENCH-SPLIT/silbench/data/
// SEQ.txt (TrackEval reads them beside the dataset's mot/ folder). InputError naming the file
// and key for a dataset that is not one, nothing written.
EvaluateOutcome RunEvaluateJob(const bench::TubeBenchConfig& config, const EvaluateOptions& options,
                               std::ostream& log);

}  // namespace silbench::experiments
