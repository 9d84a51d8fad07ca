// How good a detector is against ground-truth boxes, the COCO way (pycocotools' COCOeval for
// bounding boxes, all areas): per image and class, detections by score (at most max_detections
// per image) are matched greedily to the unmatched truth of highest IoU at or above each IoU
// threshold 0.50:0.05:0.95, real truth before ignored truth; a detection matched to ignored
// truth (crowd or flagged) counts neither way, and a crowd box may take many (its IoU is the
// intersection over the detection's area). Precision is made monotone and read at the 101
// recall points 0:0.01:1; AP is their mean, AP50-95 the mean over the thresholds, and the
// classes' mean is taken over the classes with truth. Ground truth reaches only this scorer.
#pragma once

#include <vector>

#include "silbench/perception/detection.h"

namespace silbench::bench {

struct TruthBox {
  perception::Box box;
  int class_id = 0;
  bool ignore = false;  // flagged (or another bucket's): detections on it are neither TP nor FP
  bool crowd = false;   // COCO iscrowd: ignored, IoU over the detection's area, many matches
};

struct ImageDetections {
  std::vector<TruthBox> truth;
  std::vector<perception::Detection> detections;
};

struct ClassDetectionMetrics {
  int class_id = 0;
  int truths = 0;      // not ignored
  int detections = 0;  // kept (at most max_detections per image), ignored ones included
  double ap50 = -1.0, ap75 = -1.0, ap50_95 = -1.0;  // -1: no truth of this class
  // The detector's operating point at IoU 0.5, over all its detections: TP / (TP + FP) and
  // TP / truths (0 when there is nothing to divide by).
  double precision = 0.0, recall = 0.0;
  int true_positives = 0, false_positives = 0;
  // At IoU 0.5: the interpolated precision at recall 0, 0.01, ... 1 (COCO's 101 points) and the
  // raw curve, one point per counted detection in score order.
  std::vector<double> precision_at_recall;
  std::vector<double> curve_recall, curve_precision;
};

struct DetectionMetrics {
  int images = 0;
  int truths = 0, detections = 0;
  double ap50 = -1.0, ap75 = -1.0, ap50_95 = -1.0;  // means over the classes with truth
  double precision = 0.0, recall = 0.0;             // over all classes' TP, FP and truth
  std::vector<ClassDetectionMetrics> classes;       // ascending class id
};

// The IoU thresholds 0.50, 0.55, ... 0.95, as COCOeval computes them.
std::vector<double> CocoIouThresholds();

// Boxes in each image's pixels; max_detections >= 0 (not checked). Throws nothing.
DetectionMetrics EvaluateDetections(const std::vector<ImageDetections>& images,
                                    int max_detections = 100);

}  // namespace silbench::bench
