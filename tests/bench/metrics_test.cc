// The COCO AP and the TrackEval tracking metrics against hand-worked cases.
#include <gtest/gtest.h>

#include <cmath>

#include "silbench/bench/metrics/detection_metrics.h"
#include "silbench/bench/metrics/tracking_metrics.h"

namespace silbench::bench {
namespace {

using perception::Box;
using perception::Detection;

Box Square(double x, double y, double side = 10.0) { return {x, y, x + side, y + side}; }
TruthBox Truth(const Box& b, bool ignore = false) { return {b, 0, ignore, false}; }
Detection Det(const Box& b, double score) { return {b, score, 0}; }

TEST(DetectionMetricsTest, PerfectDetectorScoresOne) {
  std::vector<ImageDetections> images(3);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 2; ++k) {
      const Box b = Square(30.0 * k, 10.0 * i);
      images[i].truth.push_back(Truth(b));
      images[i].detections.push_back(Det(b, 0.9 - 0.1 * k));
    }
  }
  const DetectionMetrics m = EvaluateDetections(images);
  EXPECT_EQ(m.truths, 6);
  EXPECT_DOUBLE_EQ(m.ap50, 1.0);
  EXPECT_DOUBLE_EQ(m.ap50_95, 1.0);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
}

TEST(DetectionMetricsTest, ShiftedBoxesLoseTheStrictThresholds) {
  // Shifted by 2 px of 10: IoU = 80 / 120 = 0.667, a match at 0.50..0.65 only (4 of 10).
  std::vector<ImageDetections> images(1);
  images[0].truth = {Truth(Square(0, 0))};
  images[0].detections = {Det(Square(2, 0), 0.8)};
  const DetectionMetrics m = EvaluateDetections(images);
  EXPECT_DOUBLE_EQ(m.ap50, 1.0);
  EXPECT_DOUBLE_EQ(m.ap75, 0.0);
  EXPECT_NEAR(m.ap50_95, 0.4, 1e-12);
}

TEST(DetectionMetricsTest, DuplicateIsAFalsePositive) {
  // Two truths; a duplicate of the first scores between the two true positives.
  std::vector<ImageDetections> images(1);
  images[0].truth = {Truth(Square(0, 0)), Truth(Square(50, 0))};
  images[0].detections = {Det(Square(0, 0), 0.9), Det(Square(0, 0), 0.8), Det(Square(50, 0), 0.7)};
  const DetectionMetrics m = EvaluateDetections(images);
  // Curve: (r 0.5, p 1), (0.5, 0.5), (1, 0.667); monotone: 1 up to r 0.5, 0.667 after.
  // 101 points: r = 0 .. 0.50 (51 points) at 1, r = 0.51 .. 1 (50 points) at 2/3.
  EXPECT_NEAR(m.ap50, (51 * 1.0 + 50 * (2.0 / 3.0)) / 101.0, 1e-12);
  EXPECT_EQ(m.classes[0].true_positives, 2);
  EXPECT_EQ(m.classes[0].false_positives, 1);
  EXPECT_NEAR(m.precision, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
}

TEST(DetectionMetricsTest, MissedTruthCapsRecall) {
  std::vector<ImageDetections> images(2);
  images[0].truth = {Truth(Square(0, 0))};
  images[0].detections = {Det(Square(0, 0), 0.9)};
  images[1].truth = {Truth(Square(0, 0))};  // never found
  const DetectionMetrics m = EvaluateDetections(images);
  EXPECT_NEAR(m.ap50, 51.0 / 101.0, 1e-12);  // precision 1 up to recall 0.5
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
}

TEST(DetectionMetricsTest, IgnoredAndCrowdTruthCountNeitherWay) {
  std::vector<ImageDetections> images(1);
  images[0].truth = {Truth(Square(0, 0)),
                     Truth(Square(50, 0), /*ignore=*/true),
                     {Box{100, 0, 200, 100}, 0, false, /*crowd=*/true}};
  images[0].detections = {Det(Square(0, 0), 0.5), Det(Square(50, 0), 0.9),
                          Det(Square(110, 10), 0.8), Det(Square(150, 50), 0.7)};
  const DetectionMetrics m = EvaluateDetections(images);
  EXPECT_EQ(m.truths, 1);
  EXPECT_DOUBLE_EQ(m.ap50, 1.0);  // only the real truth's detection counts
  EXPECT_EQ(m.classes[0].false_positives, 0);
}

TEST(DetectionMetricsTest, ClassesAreScoredApartAndAveraged) {
  std::vector<ImageDetections> images(1);
  images[0].truth = {Truth(Square(0, 0)), {Square(50, 0), 1, false, false}};
  images[0].detections = {Det(Square(0, 0), 0.9), {Square(0, 0), 0.8, 1}};  // class 1 misplaced
  const DetectionMetrics m = EvaluateDetections(images);
  ASSERT_EQ(m.classes.size(), 2u);
  EXPECT_DOUBLE_EQ(m.classes[0].ap50, 1.0);
  EXPECT_DOUBLE_EQ(m.classes[1].ap50, 0.0);
  EXPECT_DOUBLE_EQ(m.ap50, 0.5);
}

MotBox B(int id, double x, bool distractor = false) { return {id, Square(x, 0), distractor}; }

TEST(TrackingMetricsTest, PerfectTrackerScoresOne) {
  MotSequence seq;
  for (int f = 0; f < 5; ++f) seq.push_back({{B(1, f), B(2, 50 + f)}, {B(7, f), B(9, 50 + f)}});
  const TrackingMetrics m = EvaluateTracking(seq);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.motp, 1.0);
  EXPECT_DOUBLE_EQ(m.idf1, 1.0);
  EXPECT_DOUBLE_EQ(m.hota, 1.0);
  EXPECT_DOUBLE_EQ(m.deta, 1.0);
  EXPECT_DOUBLE_EQ(m.assa, 1.0);
  EXPECT_DOUBLE_EQ(m.loca, 1.0);
  EXPECT_EQ(m.counts.idsw, 0);
  EXPECT_EQ(m.counts.mt, 2);
}

TEST(TrackingMetricsTest, IdSwitchHandWorked) {
  // One object over 4 frames; the tracker calls it 1, 1, then 2, 2 (exact boxes).
  MotSequence seq;
  for (int f = 0; f < 4; ++f) seq.push_back({{B(5, 0)}, {B(f < 2 ? 1 : 2, 0)}});
  const TrackingMetrics m = EvaluateTracking(seq);
  EXPECT_EQ(m.counts.idsw, 1);
  EXPECT_EQ(m.counts.clear_tp, 4);
  EXPECT_DOUBLE_EQ(m.mota, (4.0 - 0 - 1) / 4.0);
  // IDF1: the best one-to-one id match covers 2 of 4 frames: IDTP 2, IDFN 2, IDFP 2.
  EXPECT_EQ(m.counts.idtp, 2);
  EXPECT_DOUBLE_EQ(m.idf1, 0.5);
  // HOTA at every alpha: DetA 1; AssA = each TP's Jaccard 2 / (4 + 2 - 2) = 0.5; HOTA sqrt(0.5).
  EXPECT_DOUBLE_EQ(m.deta, 1.0);
  EXPECT_NEAR(m.assa, 0.5, 1e-12);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), 1e-12);
}

TEST(TrackingMetricsTest, MissesFalsePositivesAndLocalisation) {
  // Frame 1: truth found with IoU 80/120; frame 2: truth missed, a false track elsewhere.
  MotSequence seq{{{B(1, 0)}, {{3, Square(2, 0), false}}}, {{B(1, 0)}, {B(4, 100)}}};
  const TrackingMetrics m = EvaluateTracking(seq);
  EXPECT_EQ(m.counts.clear_tp, 1);
  EXPECT_EQ(m.counts.clear_fn, 1);
  EXPECT_EQ(m.counts.clear_fp, 1);
  EXPECT_DOUBLE_EQ(m.mota, 0.0);
  EXPECT_NEAR(m.motp, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.idf1, 1.0 / (1.0 + 0.5 + 0.5), 1e-12);
  // HOTA: alphas 0.05..0.65 (13 of 19) match (IoU 0.667): DetA 1/3 each, AssA 1/(2+1-1)=0.5.
  EXPECT_NEAR(m.deta, 13.0 / 19.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.hota, 13.0 / 19.0 * std::sqrt(1.0 / 3.0 * 0.5), 1e-12);
  EXPECT_NEAR(m.loca, (13.0 * (2.0 / 3.0) + 6.0 * 1.0) / 19.0, 1e-12);  // LocA 1 without TP
}

TEST(TrackingMetricsTest, DistractorsAndTheirTracksAreRemoved) {
  // A distractor tracked by id 8, a real object tracked by id 7: as if there were no 8.
  MotSequence seq;
  for (int f = 0; f < 3; ++f) seq.push_back({{B(1, 0), B(2, 50, true)}, {B(7, 0), B(8, 50)}});
  const TrackingMetrics m = EvaluateTracking(seq);
  EXPECT_EQ(m.counts.gt_dets, 3);
  EXPECT_EQ(m.counts.tracker_dets, 3);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.hota, 1.0);
}

TEST(TrackingMetricsTest, EmptyTrackerAndSequencesCombine) {
  MotSequence missed{{{B(1, 0)}, {}}, {{B(1, 0)}, {}}};
  const TrackingMetrics alone = EvaluateTracking(missed);
  EXPECT_EQ(alone.counts.clear_fn, 2);
  EXPECT_DOUBLE_EQ(alone.mota, 0.0);
  EXPECT_DOUBLE_EQ(alone.hota, 0.0);
  MotSequence perfect{{{B(1, 0)}, {B(1, 0)}}, {{B(1, 0)}, {B(1, 0)}}};
  const TrackingMetrics both = TrackingMetricsOf({CountTracking(missed), CountTracking(perfect)});
  EXPECT_DOUBLE_EQ(both.mota, 0.5);
  EXPECT_NEAR(both.deta, 0.5, 1e-12);
  EXPECT_NEAR(both.assa, 1.0, 1e-12);  // AssA weighted by the matches (all in `perfect`)
}

}  // namespace
}  // namespace silbench::bench
