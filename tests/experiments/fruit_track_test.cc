// The fruit tracking of the YOLACT paper (§3.3): the classical fruit detector on hand-drawn
// images (a whole fruit scores near 1, a half-hidden one near 0.5, classes by colour), a settled
// cluster sways once a breeze blows, and `silbench fruit-track` follows the fruits past a tree:
// its tables hold measured values within the bounds stated here, its outputs repeat byte for
// byte and TrackEval's files are there; bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "perception/refused_as_bug.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/sensor_frame.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/jobs/fruit_track_job.h"
#include "silbench/perception/picking/fruit_detector.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ReadText;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kOrchard = SourceDir() + "/scenes/litchi_orchard.yaml";

void Disc(ImageRgb8* im, double cx, double cy, double r, std::array<std::uint8_t, 3> rgb) {
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r)
        for (int c = 0; c < 3; ++c)
          im->data[(static_cast<std::size_t>(y) * im->width + x) * 3 + c] = rgb[c];
}

TEST(FruitDetectorTest, WholeFruitsScoreNearOneAHalfHiddenOneNearAHalfAndClassesGoByColour) {
  ImageRgb8 im(240, 120, 3);
  for (std::size_t i = 0; i < im.data.size(); i += 3) {  // a grey-brown ground
    im.data[i] = 92;
    im.data[i + 1] = 84;
    im.data[i + 2] = 61;
  }
  Disc(&im, 40, 50, 15, {170, 30, 32});   // ripe
  Disc(&im, 110, 50, 15, {175, 36, 30});  // ripe, its right half behind a leaf
  for (int y = 20; y < 90; ++y)
    for (int x = 110; x < 140; ++x) {
      const std::size_t at = (static_cast<std::size_t>(y) * im.width + x) * 3;
      im.data[at] = 50;
      im.data[at + 1] = 107;
      im.data[at + 2] = 41;
    }
  Disc(&im, 190, 60, 15, {184, 148, 66});  // half-mature
  SensorFrame frame;
  frame.rgb = im;
  perception::FruitDetectorConfig config;
  config.half_mature = perception::FruitDetectorConfig::DefaultHalfMature();
  const perception::FruitDetector detector(config);
  const std::vector<perception::Detection> d = detector.Detect(frame);
  ASSERT_EQ(d.size(), 3u);
  // Ripe first, in raster order of their centres, then the half-mature one.
  EXPECT_EQ(d[0].class_id, perception::kRipeFruit);
  EXPECT_EQ(d[1].class_id, perception::kRipeFruit);
  EXPECT_EQ(d[2].class_id, perception::kHalfMatureFruit);
  EXPECT_NEAR(d[0].box.x0, 25, 1);
  EXPECT_NEAR(d[0].box.x1, 56, 1);
  EXPECT_NEAR(d[0].box.y0, 35, 1);
  EXPECT_NEAR(d[0].box.y1, 66, 1);
  EXPECT_GT(d[0].score, 0.9);
  EXPECT_GT(d[2].score, 0.9);
  // The half-hidden one: its left half's box (x 95..110), about half of its disc's score.
  EXPECT_NEAR(d[1].box.x0, 95, 1);
  EXPECT_NEAR(d[1].box.x1, 110, 1);
  EXPECT_GT(d[1].score, 0.35);
  EXPECT_LT(d[1].score, 0.65);
  // Without the half-mature class the yellow fruit is not found.
  config.half_mature_enabled = false;
  EXPECT_EQ(perception::FruitDetector(config).Detect(frame).size(), 2u);
  // An invalid config is a bug of the caller (the job checks the split it scales first).
  config.split.min_radius_px = 0.3;
  const std::string what =
      testing::RefusedAsBug([&] { const perception::FruitDetector refused(config); });
  EXPECT_EQ(what.rfind("invalid FruitDetectorConfig: min_radius_px:", 0), 0u) << what;
}

TEST(FruitTrackTest, ASettledClusterSwaysOnceABreezeBlowsAndStaysStillWithout) {
  sim::ClusterWorldConfig c;
  const sim::ClusterSpec spec = sim::GenerateCluster(c.cluster, 3);
  sim::ClusterWorld calm(c, spec, 1), breezy(c, spec, 1);
  ASSERT_TRUE(calm.Settle().settled);
  ASSERT_TRUE(breezy.Settle().settled);
  const sim::ClusterSnapshot before = breezy.Snapshot();
  breezy.Breeze(0.02, 1.0);
  calm.Breeze(0.0, 1.0);
  const SimTime until = breezy.time() + SecondsToSimTime(2.0);
  breezy.StepTo(until);
  calm.StepTo(until);
  double moved = 0.0, still = 0.0;
  const sim::ClusterSnapshot a = breezy.Snapshot(), b = calm.Snapshot();
  for (std::size_t i = 0; i < a.fruits.size(); ++i) {
    moved = std::max(moved, (a.fruits[i].translation() - before.fruits[i].translation()).norm());
    still = std::max(still, (b.fruits[i].translation() - before.fruits[i].translation()).norm());
  }
  EXPECT_GT(moved, 0.003);  // m: a breeze of 0.02 N on a ~20 g fruit
  EXPECT_LT(moved, 0.10);
  EXPECT_LT(still, 0.002);  // the settled cluster's creep under the air's damping
  EXPECT_GT(moved, 3.0 * still);
  EXPECT_THROW(breezy.Breeze(-1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(breezy.Breeze(0.01, 0.0), std::invalid_argument);
}

int FruitTrack(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " fruit-track " + args, "fruit_track_last.log",
                      out);
}

TEST(FruitTrackTest, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = ScratchDir("fruit_track_bad");
  const std::pair<const char*, const char*> cases[] = {
      {"--set fruit_track.speed=0", "key 'fruit_track.speed': must be in [0.01, 5]"},
      {"--set fruit_track.score_thresholds=[0.5,1.5]", "key 'fruit_track.score_thresholds'"},
      {"--set fruit_track.tracker.track_buffr=3", "fruit_track.tracker.track_buffr"},
      {"--set fruit_track.detector.half_mature.hue_min=200", "fruit_track.detector.half_mature"},
      {"--set fruit_track.detector.model=no_such_fruits.onnx",
       "no_such_fruits.onnx: key 'fruit_track.detector.model': model file not found"},
      // The classical split scaled to 10 m (0.6 / 10 of picking.fruit_*): 5 px -> 0.3 px.
      {"--set fruit_track.detector.kind=classical --set fruit_track.distance=10",
       "key 'fruit_track.distance': picking.fruit_min_radius_px: must be in [0.5, 1000], got 0.3"},
      {"--sequences 0", "--sequences"}};
  for (const auto& [args, message] : cases) {
    std::string log;
    EXPECT_EQ(FruitTrack(kOrchard + " " + args + " --out " + dir + "/out", &log), 2) << args;
    EXPECT_NE(log.find(message), std::string::npos) << args << "\n" << log;
    EXPECT_FALSE(fs::exists(dir + "/out"));
  }
  std::string log;
  EXPECT_EQ(FruitTrack(SourceDir() + "/scenes/litchi_bench.yaml --out " + dir + "/out", &log), 2);
  EXPECT_NE(log.find("needs an orchard: section"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

// A short drive (0.3 m at 0.15 m/s, 31 frames) past seed 1's tree: the bounds hold measured
// values (ByteTrack at the paper's settings), not the truth.
const char* kShortDrive = " --sequences 1 --set fruit_track.span=[-0.15,0.15]";

TEST(FruitTrackTest, TheFruitsOfATreeAreFollowedPastItAndTheOutputsRepeatByteForByte) {
  const std::string dir = ScratchDir("fruit_track_run");
  // The same drive in this process and by the command line.
  silbench::bench::SceneLoadOptions o;
  o.overrides = {"fruit_track.span=[-0.15,0.15]"};
  const auto config = silbench::bench::LoadLitchiScene(kOrchard, o);
  experiments::FruitTrackJobOptions opt;
  opt.sequences = 1;
  opt.out_dir = dir + "/a";
  std::ostringstream log;
  const experiments::FruitTrackResult r = experiments::RunFruitTrackJob(config, opt, log);
  ASSERT_EQ(FruitTrack(kOrchard + kShortDrive + " --out " + dir + "/b"), 0);
  for (const char* f :
       {"summary.json", "table3.md", "table4.md", "thresholds.csv", "sequences.csv",
        "mot/trackers/SILBENCH-fruit/bytetrack/data/seq_000.txt",
        "mot/gt/SILBENCH-fruit/seq_000/gt/gt.txt", "mot/gt/SILBENCH-fruit/seq_000/det/det.txt"}) {
    EXPECT_EQ(ReadText(dir + "/a/" + f), ReadText(dir + "/b/" + f)) << f;
  }
  EXPECT_TRUE(fs::exists(dir + "/a/table3.png"));
  EXPECT_EQ(ReadText(dir + "/a/mot/gt/seqmaps/SILBENCH-fruit.txt"), "name\nseq_000\n");
  // TrackEval's layout, read back by the project's own MOTChallenge readers.
  const experiments::MotSeqinfoData info =
      experiments::ReadMotSeqinfo(dir + "/a/mot/gt/SILBENCH-fruit/seq_000/seqinfo.ini");
  EXPECT_EQ(info.length, 31);
  EXPECT_EQ(info.fps, 15.0);
  const silbench::bench::MotFrameBoxes gt =
      experiments::ReadMotGroundTruth(dir + "/a/mot/gt/SILBENCH-fruit/seq_000/gt/gt.txt");
  EXPECT_EQ(gt.size(), 31u);

  ASSERT_EQ(r.sequences.size(), 1u);
  EXPECT_EQ(r.sequences[0].frames, 31);
  EXPECT_EQ(r.sequences[0].settled, r.sequences[0].clusters);
  EXPECT_GE(r.sequences[0].fruits, 15);
  EXPECT_GE(r.sequences[0].half_mature, 1);
  // Tracked, not perfect: the classical split merges fruits that overlap in the image.
  EXPECT_GT(r.all.mota, 0.1);
  EXPECT_LT(r.all.mota, 0.95);
  EXPECT_GT(r.all.idf1, 0.3);
  EXPECT_GT(r.all.motp, 0.6);
  EXPECT_GT(r.ripe.counts.gt_ids, r.half_mature.counts.gt_ids);
  EXPECT_GT(r.half_mature.counts.gt_ids, 0);
  // Table 3: the thresholds in order; the higher the threshold, the fewer boxes the tracker
  // outputs; the SORT-like tracker never outputs more than ByteTrack at the same threshold.
  ASSERT_EQ(r.thresholds.size(), 7u);
  for (std::size_t i = 1; i < r.thresholds.size(); ++i) {
    EXPECT_GT(r.thresholds[i].score, r.thresholds[i - 1].score);
    EXPECT_LE(r.thresholds[i].byte.counts.tracker_dets,
              r.thresholds[i - 1].byte.counts.tracker_dets);
  }
  for (const experiments::FruitTrackThreshold& t : r.thresholds)
    EXPECT_LE(t.sort.counts.tracker_dets, t.byte.counts.tracker_dets) << t.score;
  EXPECT_LT(r.thresholds.back().byte.counts.tracker_dets,
            r.thresholds.front().byte.counts.tracker_dets / 2);
  // The scene's tracker settings are the 0.5 threshold's row.
  EXPECT_EQ(r.thresholds[3].score, 0.5);
  EXPECT_EQ(r.thresholds[3].byte.counts.clear_tp, r.all.counts.clear_tp);
}

}  // namespace
}  // namespace silbench
