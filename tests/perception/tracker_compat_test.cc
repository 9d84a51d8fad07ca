// perception.tracker.compat: hand-made sequences that separate the default (time-aware) tracker
// from the reference ByteTrack (ifzhang/ByteTrack, yolox/tracker) at each point docs/tracker.md
// lists. The `reference` outputs are what the reference implementation gives on the same
// detections (run outside the project with its lap and cython_bbox semantics).
#include <gtest/gtest.h>

#include <vector>

#include "silbench/perception/byte_tracker.h"

namespace silbench::perception {
namespace {

using Frame = std::vector<Detection>;
using Ids = std::vector<std::vector<int>>;

Detection Box(double x0, double y0, double w, double h, double score = 0.9) {
  return {{x0, y0, x0 + w, y0 + h}, score, 0};
}
Detection B(double dx = 0.0, double score = 0.9) { return Box(100 + dx, 100, 50, 100, score); }
Detection Q(double dx) { return Box(100 + dx, 100, 100, 100); }
const Frame kEmpty;

struct Outcome {
  Ids ids;
  std::vector<std::vector<Track>> tracks;
};

// Frame k at k / frame_rate seconds unless `times` (seconds) are given.
Outcome RunTracker(TrackerCompat compat, const std::vector<Frame>& frames, double frame_rate = 30.0,
                   const std::vector<double>& times = {}) {
  ByteTrackConfig c;
  c.compat = compat;
  c.frame_rate = frame_rate;
  ByteTracker tracker(c);
  Outcome o;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = times.empty() ? static_cast<double>(k) / frame_rate : times[k];
    const std::vector<Track> out = tracker.Update(frames[k], SecondsToSimTime(t));
    o.tracks.push_back(out);
    o.ids.emplace_back();
    for (const Track& tr : out) o.ids.back().push_back(tr.id);
  }
  return o;
}

std::vector<Frame> Repeat(const std::vector<Frame>& head, int empty,
                          const std::vector<Frame>& tail) {
  std::vector<Frame> f = head;
  f.insert(f.end(), static_cast<std::size_t>(empty), kEmpty);
  f.insert(f.end(), tail.begin(), tail.end());
  return f;
}

constexpr TrackerCompat kRef = TrackerCompat::kReference;
constexpr TrackerCompat kDefault = TrackerCompat::kSilbench;

// (a) Unconfirmed tracks: the reference confirms them without a Kalman predict, so a track born
// after frame 1 is confirmed with zero velocity.
TEST(TrackerCompatTest, UnconfirmedTracksAreNotPredictedInReferenceMode) {
  const std::vector<Frame> f = {kEmpty, {B(0)}, {B(10)}, {B(20)}, {B(30)}};
  const Outcome ref = RunTracker(kRef, f), def = RunTracker(kDefault, f);
  const double ref_x0[] = {108.0, 117.2, 128.1}, def_x0[] = {108.7, 118.0, 128.3};
  for (int k = 2; k < 5; ++k) {
    ASSERT_EQ(ref.ids[k], std::vector<int>{1});
    ASSERT_EQ(def.ids[k], std::vector<int>{1});
    EXPECT_NEAR(ref.tracks[k][0].kalman_box.x0, ref_x0[k - 2], 0.05) << k;
    EXPECT_NEAR(def.tracks[k][0].kalman_box.x0, def_x0[k - 2], 0.05) << k;
  }
}

// (b) A score exactly at track_thresh: the reference drops it (strict > and <).
TEST(TrackerCompatTest, AScoreAtTrackThreshIsDroppedInReferenceMode) {
  const std::vector<Frame> f = {{B()}, {B(0, 0.5)}, {B()}};
  EXPECT_EQ(RunTracker(kRef, f).ids, (Ids{{1}, {}, {1}}));
  EXPECT_EQ(RunTracker(kDefault, f).ids, (Ids{{1}, {1}, {1}}));
  // 0.6 starts a track and 0.1 is dropped in both.
  const std::vector<Frame> g = {kEmpty, {B(0, 0.6)}, {B()}, {B(0, 0.1)}, {B()}};
  EXPECT_EQ(RunTracker(kRef, g).ids, (Ids{{}, {}, {1}, {}, {1}}));
  EXPECT_EQ(RunTracker(kDefault, g).ids, (Ids{{}, {}, {1}, {}, {1}}));
}

// (c) Dropped frames: the reference takes one Kalman step per update whatever the time.
TEST(TrackerCompatTest, DroppedFramesAreOneStepInReferenceMode) {
  const std::vector<Frame> f = {{B(0)}, {B(10)}, {B(20)}, {B(30)}, {B(90)}, {B(100)}};
  std::vector<double> times;
  for (int k : {0, 1, 2, 3, 9, 10}) times.push_back(k / 30.0);
  EXPECT_EQ(RunTracker(kRef, f, 30.0, times).ids, (Ids{{1}, {1}, {1}, {1}, {}, {2}}));
  EXPECT_EQ(RunTracker(kDefault, f, 30.0, times).ids, (Ids{{1}, {1}, {1}, {1}, {1}, {1}}));
}

// (d) A track removed for age stays in the reference's lost list one frame more (found again
// there), and its id stays removed: lost again, it is dropped at once.
TEST(TrackerCompatTest, ARemovedTrackLingersOneFrameInReferenceMode) {
  const std::vector<Frame> f = Repeat({{B()}}, 31, {{B()}, {B()}, kEmpty, {B()}, {B()}});
  const Ids ref = RunTracker(kRef, f).ids, def = RunTracker(kDefault, f).ids;
  const Ids ref_tail = {{1}, {1}, {}, {}, {2}}, def_tail = {{}, {2}, {}, {2}, {2}};
  EXPECT_EQ(Ids(ref.begin() + 32, ref.end()), ref_tail);
  EXPECT_EQ(Ids(def.begin() + 32, def.end()), def_tail);
}

// (e) IoU with the +1-pixel convention: small boxes 3 px apart still match.
TEST(TrackerCompatTest, IoUPlusOnePixelInReferenceMode) {
  const std::vector<Frame> f = {{Box(10, 10, 4, 4)}, {Box(13, 10, 4, 4)}, {Box(16, 10, 4, 4)}};
  EXPECT_EQ(RunTracker(kRef, f).ids, (Ids{{1}, {1}, {1}}));
  EXPECT_EQ(RunTracker(kDefault, f).ids, (Ids{{1}, {}, {}}));
  EXPECT_NEAR(IoUPlusOne({10, 10, 14, 14}, {13, 10, 17, 14}), 10.0 / 40.0, 1e-12);
  EXPECT_NEAR(IoU({10, 10, 14, 14}, {13, 10, 17, 14}), 4.0 / 28.0, 1e-12);
}

// (f) The lost buffer: int(frame_rate / 30 * track_buffer) against ceil.
TEST(TrackerCompatTest, LostBufferIsTruncatedInReferenceMode) {
  const std::vector<Frame> f = Repeat({{B()}}, 30, {{B()}, kEmpty, {B()}, {B()}});
  const Ids ref = RunTracker(kRef, f, 29.97).ids, def = RunTracker(kDefault, f, 29.97).ids;
  EXPECT_EQ(Ids(ref.begin() + 31, ref.end()), (Ids{{1}, {}, {}, {2}}));
  EXPECT_EQ(Ids(def.begin() + 31, def.end()), (Ids{{1}, {}, {1}, {1}}));
}

// (g) A duplicate pair of equal age: the reference drops the tracked one.
TEST(TrackerCompatTest, DuplicateTieDropsTheTrackedOneInReferenceMode) {
  const std::vector<Frame> f = {{Q(0)}, {Q(0), Q(2)}, {Q(0), Q(2)}, {Q(0), Q(2)}, {Q(2)}, {Q(2)}};
  const Ids ref = RunTracker(kRef, f).ids, def = RunTracker(kDefault, f).ids;
  EXPECT_EQ(Ids(ref.begin() + 4, ref.end()), (Ids{{}, {1}}));
  EXPECT_EQ(Ids(def.begin() + 4, def.end()), (Ids{{2}, {2}}));
}

// (h) Duplicates are decided pair by pair in the reference.
TEST(TrackerCompatTest, DuplicatesArePairwiseInReferenceMode) {
  const std::vector<Frame> f = {{Q(0), Q(4)},       {Q(0), Q(4)}, {Q(0), Q(2), Q(4)},
                                {Q(0), Q(2), Q(4)}, {Q(0), Q(2)}, {Q(0), Q(2)}};
  const Ids ref = RunTracker(kRef, f).ids, def = RunTracker(kDefault, f).ids;
  EXPECT_EQ(Ids(ref.begin() + 4, ref.end()), (Ids{{1}, {1}}));
  EXPECT_EQ(Ids(def.begin() + 4, def.end()), (Ids{{1, 3}, {1, 3}}));
}

// Without any of these corner cases the two modes agree.
TEST(TrackerCompatTest, PlainSequencesAgree) {
  std::vector<Frame> f;
  for (int k = 0; k < 60; ++k) f.push_back({Box(20 + 7.0 * k, 50, 60, 120, 0.85)});
  const Outcome ref = RunTracker(kRef, f), def = RunTracker(kDefault, f);
  EXPECT_EQ(ref.ids, def.ids);
}

}  // namespace
}  // namespace silbench::perception
