// perception/: the assignment solver against brute force, the Kalman filter against hand-computed
// values, ByteTrack replays (recorded detections in, expected ids out), the PTA conventions and
// the trigger pipeline's refusal of an invalid config.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <random>

#include "perception/refused_as_bug.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/kalman_box_filter.h"
#include "silbench/perception/linear_assignment.h"
#include "silbench/perception/pta_trigger.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::perception {
namespace {

using silbench::testing::RefusedAsBug;

// ---------- assignment ----------

// Best total over all partial matchings: matched costs (each <= limit) + limit/2 per unmatched
// row and column.
double BruteForce(const std::vector<std::vector<double>>& c, double limit) {
  const int rows = static_cast<int>(c.size());
  const int cols = rows ? static_cast<int>(c[0].size()) : 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<char> used(cols, 0);
  std::function<void(int, double, int)> rec = [&](int r, double acc, int matched) {
    if (r == rows) {
      best = std::min(best, acc + 0.5 * limit * ((rows - matched) + (cols - matched)));
      return;
    }
    rec(r + 1, acc, matched);  // leave row r unmatched
    for (int j = 0; j < cols; ++j) {
      if (used[j] || c[r][j] > limit) continue;
      used[j] = 1;
      rec(r + 1, acc + c[r][j], matched + 1);
      used[j] = 0;
    }
  };
  rec(0, 0.0, 0);
  return best;
}

double Total(const std::vector<std::vector<double>>& c, const Assignment& a, double limit) {
  double t = 0.0;
  for (const auto& [r, col] : a.matches) {
    EXPECT_LE(c[r][col], limit);
    t += c[r][col];
  }
  return t + 0.5 * limit * (a.unmatched_rows.size() + a.unmatched_cols.size());
}

TEST(AssignmentTest, MatchesBruteForceOnRandomSmallMatrices) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 6);
    const int cols = 1 + static_cast<int>(rng() % 6);
    const double limit = trial % 3 == 0 ? 1.0 : 0.5 + 0.4 * u(rng);
    std::vector<std::vector<double>> c(rows, std::vector<double>(cols));
    for (auto& row : c)
      for (double& v : row) v = u(rng);
    const Assignment a = SolveAssignment(c, cols, limit);
    EXPECT_NEAR(Total(c, a, limit), BruteForce(c, limit), 1e-9) << "trial " << trial;
    EXPECT_EQ(a.matches.size() + a.unmatched_rows.size(), static_cast<std::size_t>(rows));
    EXPECT_EQ(a.matches.size() + a.unmatched_cols.size(), static_cast<std::size_t>(cols));
  }
}

TEST(AssignmentTest, EmptyAndAboveLimit) {
  EXPECT_TRUE(SolveAssignment({}, 0, 0.8).matches.empty());
  EXPECT_EQ(SolveAssignment({}, 3, 0.8).unmatched_cols, (std::vector<int>{0, 1, 2}));
  const Assignment a = SolveAssignment({{0.9, 0.95}}, 2, 0.8);
  EXPECT_TRUE(a.matches.empty());
  EXPECT_EQ(a.unmatched_rows, std::vector<int>{0});
  EXPECT_EQ(a.unmatched_cols, (std::vector<int>{0, 1}));
}

TEST(AssignmentTest, HungarianSquareIsOptimal) {
  const std::vector<std::vector<double>> c = {{4, 1, 3}, {2, 0, 5}, {3, 2, 2}};
  const std::vector<int> col = HungarianSquare(c);
  EXPECT_EQ(col, (std::vector<int>{1, 0, 2}));  // 1 + 2 + 2 = 5
}

// ---------- Kalman ----------

TEST(KalmanTest, InitiatePredictUpdateMatchHandComputedValues) {
  KalmanBoxState s = KalmanBoxFilter::Initiate(Eigen::Vector4d(100, 50, 0.5, 40));
  // std: 2 h / 20 = 4 (position), 10 h / 160 = 2.5 (velocity)
  EXPECT_DOUBLE_EQ(s.covariance(0, 0), 16.0);
  EXPECT_DOUBLE_EQ(s.covariance(4, 4), 6.25);
  EXPECT_DOUBLE_EQ(s.covariance(2, 2), 1e-4);
  KalmanBoxFilter::Predict(&s);
  EXPECT_DOUBLE_EQ(s.covariance(0, 0), 16.0 + 6.25 + 4.0);  // P + Q with (h/20)^2 = 4
  EXPECT_DOUBLE_EQ(s.covariance(0, 4), 6.25);
  EXPECT_DOUBLE_EQ(s.covariance(4, 4), 6.25 + 0.0625);
  KalmanBoxFilter::Update(&s, Eigen::Vector4d(104, 50, 0.5, 40));
  // x is decoupled: gain 26.25 / (26.25 + 4) on x, 6.25 / 30.25 on vx.
  EXPECT_NEAR(s.mean[0], 100 + 4 * 26.25 / 30.25, 1e-12);
  EXPECT_NEAR(s.mean[4], 4 * 6.25 / 30.25, 1e-12);
  EXPECT_NEAR(s.mean[1], 50.0, 1e-12);
  EXPECT_NEAR(s.covariance(0, 0), 26.25 * 4.0 / 30.25, 1e-12);
  // A constant-velocity track converges to its velocity.
  KalmanBoxState t = KalmanBoxFilter::Initiate(Eigen::Vector4d(0, 0, 0.5, 40));
  for (int k = 1; k <= 40; ++k) {
    KalmanBoxFilter::Predict(&t);
    KalmanBoxFilter::Update(&t, Eigen::Vector4d(3.0 * k, 0, 0.5, 40));
  }
  EXPECT_NEAR(t.mean[4], 3.0, 0.05);
}

// ---------- ByteTrack replays ----------

Detection Det(double cx, double cy, double score, double w = 40, double h = 120) {
  return Detection{Box{cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2}, score, 0};
}
SimTime FrameT(int k) { return TickTime(k, 30.0); }

TEST(ByteTrackTest, SteadyTargetKeepsOneId) {
  ByteTracker tracker;
  for (int k = 0; k < 60; ++k) {
    const auto tracks = tracker.Update({Det(50 + 8.0 * k, 240, 0.9)}, FrameT(k));
    ASSERT_EQ(tracks.size(), 1u) << "frame " << k;
    EXPECT_EQ(tracks[0].id, 1);
  }
}

TEST(ByteTrackTest, ShortOcclusionKeepsIdLongOneStartsANewTrack) {
  for (const int gap : {10, 40}) {
    ByteTracker tracker;  // track_buffer = 30 frames
    int last_id = 0;
    for (int k = 0; k < 20 + gap + 10; ++k) {
      std::vector<Detection> dets;
      if (k < 20 || k >= 20 + gap) dets.push_back(Det(50 + 4.0 * k, 240, 0.9));
      const auto tracks = tracker.Update(dets, FrameT(k));
      if (!tracks.empty()) last_id = tracks[0].id;
    }
    EXPECT_EQ(last_id, gap < 30 ? 1 : 2) << "gap " << gap;
  }
}

TEST(ByteTrackTest, TwoCrossingTargetsKeepTheirIds) {
  ByteTracker tracker;
  for (int k = 0; k < 50; ++k) {
    // A moves right, B left; their boxes overlap around frame 25.
    std::vector<Detection> dets = {Det(100 + 8.0 * k, 240, 0.9), Det(500 - 8.0 * k, 260, 0.85)};
    const auto tracks = tracker.Update(dets, FrameT(k));
    ASSERT_EQ(tracks.size(), 2u) << "frame " << k;
    for (const Track& t : tracks) {
      const double expected_x = t.id == 1 ? 100 + 8.0 * k : 500 - 8.0 * k;
      EXPECT_NEAR(t.detection_box.cx(), expected_x, 1e-9) << "frame " << k << " id " << t.id;
    }
  }
}

TEST(ByteTrackTest, LowScoreDetectionsKeepATrackButStartNone) {
  ByteTracker tracker;
  for (int k = 0; k < 30; ++k) {
    const double score = (k >= 10 && k < 20) ? 0.3 : 0.9;  // blurred: low confidence
    const auto tracks = tracker.Update({Det(50 + 6.0 * k, 240, score)}, FrameT(k));
    ASSERT_EQ(tracks.size(), 1u) << "frame " << k;
    EXPECT_EQ(tracks[0].id, 1);
  }
  ByteTracker fresh;
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(fresh.Update({Det(50, 240, 0.3)}, FrameT(k)).empty());
}

TEST(ByteTrackTest, DroppedFramesArePredictedAcross) {
  ByteTracker tracker;
  int k = 0;
  for (; k < 15; ++k) tracker.Update({Det(50 + 10.0 * k, 240, 0.9)}, FrameT(k));
  k += 3;  // three frames never reach the tracker
  const auto tracks = tracker.Update({Det(50 + 10.0 * k, 240, 0.9)}, FrameT(k));
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, 1);
  EXPECT_EQ(tracker.frame_index(), k + 1);
}

// The constructor refuses an invalid config as a bug of its caller (the loader validates first).
TEST(ByteTrackTest, AnInvalidConfigIsRefusedAsABug) {
  ByteTrackConfig c;
  c.low_thresh = 0.7;  // above track_thresh
  const std::string what = RefusedAsBug([&] { ByteTracker tracker(c); });
  EXPECT_EQ(what.rfind("invalid ByteTrackConfig: low_thresh:", 0), 0u) << what;
}

// ---------- PTA ----------

const TriggerLine kLine{Eigen::Vector2d(20, 0), Eigen::Vector2d(20, 100)};

TEST(PtaTest, CrossingConventions) {
  using V = Eigen::Vector2d;
  EXPECT_TRUE(CentrePathCrosses(V(10, 50), V(30, 50), kLine));     // crossing
  EXPECT_FALSE(CentrePathCrosses(V(10, 50), V(15, 50), kLine));    // not reaching it
  EXPECT_TRUE(CentrePathCrosses(V(30, 50), V(10, 50), kLine));     // moving backwards
  EXPECT_TRUE(CentrePathCrosses(V(10, -10), V(30, 10), kLine));    // through endpoint A
  EXPECT_FALSE(CentrePathCrosses(V(10, -20), V(30, -10), kLine));  // beyond the segment
  EXPECT_FALSE(CentrePathCrosses(V(20, 10), V(20, 30), kLine));    // along the line
  EXPECT_FALSE(CentrePathCrosses(V(25, 10), V(25, 30), kLine));    // parallel to it
  EXPECT_FALSE(CentrePathCrosses(V(10, 50), V(20, 50), kLine));    // touching from the + side
  EXPECT_FALSE(CentrePathCrosses(V(20, 50), V(10, 50), kLine));    // and leaving back
  EXPECT_FALSE(CentrePathCrosses(V(10, 50), V(10, 50), kLine));    // not moving
}

TEST(PtaTest, OneTriggerPerIdEvenWhenTheTrackJitters) {
  PtaTrigger pta(kLine);
  int fired = 0;
  const double xs[] = {10, 19, 21, 19, 21, 19, 25, 30};
  for (int k = 0; k < 8; ++k) {
    const PtaOutput out = pta.Update({TrackBox{7, Box{xs[k] - 2, 40, xs[k] + 2, 60}}}, FrameT(k));
    for (const TriggerEvent& e : out.triggers) {
      EXPECT_EQ(e.track_id, 7);
      EXPECT_EQ(e.t, FrameT(2));
      EXPECT_NEAR(e.crossing_px.x(), 20.0, 1e-12);
      ++fired;
    }
  }
  EXPECT_EQ(fired, 1);
}

TEST(PtaTest, SignalRisesAtTheLeadingEdgeAndFallsAfterTheTrailingEdge) {
  PtaTrigger pta(kLine);
  std::vector<SignalEdge> edges;
  for (int k = 0; k < 12; ++k) {
    const double x0 = 2.0 + 2.0 * k;  // box 6 px wide moving right by 2 px per frame
    const PtaOutput out = pta.Update({TrackBox{3, Box{x0, 40, x0 + 6, 60}}}, FrameT(k));
    edges.insert(edges.end(), out.edges.begin(), out.edges.end());
  }
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_TRUE(edges[0].high);
  EXPECT_EQ(edges[0].t, FrameT(6));  // x1 = 2 + 12 + 6 = 20 touches the line
  EXPECT_FALSE(edges[1].high);
  EXPECT_EQ(edges[1].t, FrameT(10));  // x0 = 22 has left it
  // A box that vanishes while on the line drops the signal.
  PtaTrigger other(kLine);
  EXPECT_TRUE(other.Update({TrackBox{1, Box{15, 40, 25, 60}}}, FrameT(0)).signal);
  const PtaOutput gone = other.Update({}, FrameT(1));
  ASSERT_EQ(gone.edges.size(), 1u);
  EXPECT_FALSE(gone.signal);
}

TEST(PtaTest, LineTouchesBoxIsClosed) {
  EXPECT_TRUE(LineTouchesBox(kLine, Box{20, 40, 30, 60}));  // left edge on the line
  EXPECT_TRUE(LineTouchesBox(kLine, Box{10, 40, 20, 60}));  // right edge on the line
  EXPECT_FALSE(LineTouchesBox(kLine, Box{21, 40, 30, 60}));
  EXPECT_FALSE(LineTouchesBox(kLine, Box{10, 101, 30, 120}));  // below the segment's end
}

// ---------- the pipeline ----------

// The whole config is checked on construction, the trigger's too (a line whose A == B never
// fires) and config.detector even when a detector is given.
TEST(TriggerPipelineTest, AnInvalidConfigIsRefusedAsABug) {
  const PipelineCamera camera{30.0, 640, 480};
  TriggerPipelineConfig c;
  c.trigger.line = {100, 50, 100, 50};
  std::string what = RefusedAsBug([&] { TriggerPipeline pipeline(c, camera); });
  EXPECT_EQ(what.rfind("invalid TriggerPipelineConfig: trigger.line:", 0), 0u) << what;
  c.trigger.line = {};
  c.detector.classical.min_score = 2.0;
  const std::shared_ptr<Detector> given = MakeDetector(DetectorConfig{});
  what = RefusedAsBug([&] { TriggerPipeline pipeline(c, camera, given); });
  EXPECT_EQ(what.rfind("invalid TriggerPipelineConfig: detector.min_score:", 0), 0u) << what;
  c.detector.classical.min_score = 0.05;
  EXPECT_NO_THROW(TriggerPipeline(c, camera, given));
}

}  // namespace
}  // namespace silbench::perception
