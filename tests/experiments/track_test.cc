// silbench track: replaying a run's own detections reproduces its tracks and PTA events exactly;
// MOTChallenge det.txt input; malformed input names file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int Cli(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " " + args, "track_last.log", out);
}

const std::string kScene = SourceDir() + "/scenes/tube_bench.yaml";

// With processing-time jitter and a budget that drops frames, so frames.csv matters.
TEST(TrackTest, ReplayingARunsDetectionsReproducesItsTracksAndEvents) {
  const std::string base = ScratchDir("track_replay");
  const std::string sets =
      " --set perception.device.jitter_ms=3 --set perception.device.budget_ms=33.6"
      " --set perception.calibration.passes=0";
  std::string log;
  ASSERT_EQ(Cli("run " + kScene + " --targets 3 --out " + base + "/run" + sets, &log), 0) << log;
  const std::string frames = io::ReadFile(base + "/run/frames.csv");
  EXPECT_NE(frames.find(",0,\n"), std::string::npos) << "no dropped frame: the test proves less";
  ASSERT_EQ(Cli("track " + base + "/run/detections.csv --scene " + kScene + " --out " + base +
                    "/replay" + sets,
                &log),
            0)
      << log;
  EXPECT_EQ(io::ReadFile(base + "/replay/tracks.csv"), io::ReadFile(base + "/run/tracks.csv"));
  EXPECT_EQ(io::ReadFile(base + "/replay/events.csv"), io::ReadFile(base + "/run/events.csv"));
  const std::string events = io::ReadFile(base + "/replay/events.csv");
  EXPECT_NE(events.find(",trigger,"), std::string::npos);
  // Without frames.csv every frame is processed: the drops are gone, so the tracks differ.
  fs::copy_file(base + "/run/detections.csv", base + "/dets_only.csv");
  ASSERT_EQ(Cli("track " + base + "/dets_only.csv --scene " + kScene + " --out " + base +
                    "/replay2" + sets,
                &log),
            0)
      << log;
  EXPECT_NE(io::ReadFile(base + "/replay2/tracks.csv"), io::ReadFile(base + "/run/tracks.csv"));
  // A run that detected nothing replays to no tracks (its frames.csv says what was processed).
  fs::create_directories(base + "/empty");
  { std::ofstream(base + "/empty/detections.csv") << "frame,time_ns,x0,y0,x1,y1,score,class\n"; }
  fs::copy_file(base + "/run/frames.csv", base + "/empty/frames.csv");
  ASSERT_EQ(Cli("track " + base + "/empty/detections.csv --out " + base + "/replay3", &log), 0)
      << log;
  const std::string none = io::ReadFile(base + "/replay3/tracks.csv");
  EXPECT_EQ(std::count(none.begin(), none.end(), '\n'), 1) << none;
}

// The same detections as MOTChallenge det.txt (1-based frames and pixels) give the same tracks.
TEST(TrackTest, MotChallengeDetectionsGiveTheSameTracks) {
  const std::string base = ScratchDir("track_mot");
  std::string log;
  ASSERT_EQ(Cli("run " + kScene + " --targets 2 --set perception.calibration.passes=0 --out " +
                    base + "/run",
                &log),
            0)
      << log;
  std::ifstream in(base + "/run/detections.csv");
  std::ofstream det(base + "/det.txt");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    long long frame, t;
    double x0, y0, x1, y1, score;
    int cls;
    char c;
    ss >> frame >> c >> t >> c >> x0 >> c >> y0 >> c >> x1 >> c >> y1 >> c >> score >> c >> cls;
    det << frame + 1 << ",-1," << x0 + 1 << ',' << y0 + 1 << ',' << x1 - x0 << ',' << y1 - y0 << ','
        << std::setprecision(17) << score << ",-1,-1,-1\n";
  }
  det.close();
  ASSERT_EQ(
      Cli("track " + base + "/det.txt --scene " + kScene + " --out " + base + "/replay", &log), 0)
      << log;
  // Columns 3.. (track id, boxes, score, matched) agree row by row.
  std::istringstream a(io::ReadFile(base + "/run/tracks.csv")),
      b(io::ReadFile(base + "/replay/tracks.csv"));
  std::string la, lb;
  int rows = 0;
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    if (rows++ == 0) continue;
    EXPECT_EQ(la.substr(la.find(',', la.find(',') + 1)), lb.substr(lb.find(',', lb.find(',') + 1)))
        << "row " << rows;
  }
  EXPECT_FALSE(std::getline(b, lb));
  EXPECT_GT(rows, 20);
  EXPECT_TRUE(fs::exists(base + "/replay/mot/track.txt"));
}

// The run scores its tracker in the loop (summary.json) and writes the MOTChallenge files; the
// replay scored against the run's gt.txt gives the same metrics (the files round boxes to 1e-3).
TEST(TrackTest, ReplayScoredAgainstTheRunsGroundTruthGivesTheRunsMetrics) {
  const std::string base = ScratchDir("track_gt");
  std::string log;
  ASSERT_EQ(Cli("run " + kScene + " --targets 3 --set perception.calibration.passes=0 --out " +
                    base + "/run",
                &log),
            0)
      << log;
  const std::string gt = base + "/run/mot/gt/SILBENCH-run/run/gt/gt.txt";
  ASSERT_TRUE(fs::exists(base + "/run/mot/trackers/SILBENCH-run/silbench/data/run.txt"));
  ASSERT_EQ(Cli("track " + base + "/run/detections.csv --gt " + gt + " --scene " + kScene +
                    " --set perception.calibration.passes=0 --out " + base + "/replay",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("HOTA"), std::string::npos) << log;
  const nlohmann::json run = nlohmann::json::parse(io::ReadFile(base + "/run/summary.json"));
  const nlohmann::json replay = nlohmann::json::parse(io::ReadFile(base + "/replay/tracking.json"));
  EXPECT_GT(run.at("mota").get<double>(), 0.5);
  EXPECT_EQ(run.at("mot_idsw"), replay.at("idsw"));
  for (const char* k : {"mota", "motp", "idf1", "hota", "deta", "assa", "loca"}) {
    EXPECT_NEAR(run.at(k).get<double>(), replay.at(k).get<double>(), 1e-4) << k;
  }
}

// gt.txt as TrackEval's MOT17 preprocessing takes it: conf 0 rows and classes other than 1 and
// the distractors (2, 7, 8, 12) are dropped; a track on a distractor counts neither way.
TEST(TrackTest, GroundTruthClassesAndBadRows) {
  const std::string base = ScratchDir("track_gt_rows");
  {
    std::ofstream(base + "/gt.txt") << "1,1,11,11,20,20,1,1,1\n"      // a target
                                    << "1,2,101,11,20,20,1,8,0.05\n"  // a distractor
                                    << "1,3,201,11,20,20,0,1,1\n"     // zero-marked: dropped
                                    << "1,4,301,11,20,20,1,3,1\n";    // another class: dropped
  }
  const bench::MotFrameBoxes gt = ReadMotGroundTruth(base + "/gt.txt");
  ASSERT_EQ(gt.size(), 1u);
  ASSERT_EQ(gt.at(1).size(), 2u);
  EXPECT_FALSE(gt.at(1)[0].distractor);
  EXPECT_TRUE(gt.at(1)[1].distractor);
  EXPECT_DOUBLE_EQ(gt.at(1)[0].box.x0, 10.0);  // 1-based pixels
  // Tracks on the target and on the distractor: perfect, the distractor's track removed.
  bench::MotFrameBoxes tracks;
  tracks[1] = {{7, gt.at(1)[0].box}, {8, gt.at(1)[1].box}};
  const bench::TrackingMetrics m = bench::EvaluateTracking(bench::MotSequenceOf(gt, tracks));
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_EQ(m.counts.tracker_dets, 1);
  for (const auto& [row, why] :
       std::vector<std::pair<std::string, std::string>>{{"0,1,1,1,5,5,1,1,1", "frame"},
                                                        {"1.5,1,1,1,5,5,1,1,1", "frame"},
                                                        {"1,x,1,1,5,5,1,1,1", "id"},
                                                        {"1,1,1,1,0,5,1,1,1", "bb_width"},
                                                        {"1,1,1,1,5,5,1", "expected frame, id"}}) {
    { std::ofstream(base + "/bad.txt") << "1,1,1,1,5,5,1,1,1\n" << row << "\n"; }
    try {
      ReadMotGroundTruth(base + "/bad.txt");
      ADD_FAILURE() << row;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 2) << row;
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
  std::string log;
  EXPECT_EQ(Cli("track " + base + "/none.txt --gt " + base + "/bad.txt --out " + base + "/o", &log),
            2);
  EXPECT_FALSE(fs::exists(base + "/o"));
}

TEST(TrackTest, MalformedDetectionsExitTwoNamingFileAndLine) {
  const std::string base = ScratchDir("track_bad");
  {
    std::ofstream(base + "/det.txt") << "1,-1,10,10,20,20,0.9\n2,-1,10,ten,20,20,0.9\n";
    std::ofstream(base + "/score.txt") << "1,-1,10,10,20,20,1.7\n";
  }
  std::string log;
  EXPECT_EQ(Cli("track " + base + "/det.txt --out " + base + "/o1", &log), 2);
  EXPECT_NE(log.find("det.txt:2"), std::string::npos) << log;
  EXPECT_NE(log.find("bb_top"), std::string::npos) << log;
  EXPECT_EQ(Cli("track " + base + "/score.txt --out " + base + "/o2", &log), 2);
  EXPECT_NE(log.find("score"), std::string::npos) << log;
  EXPECT_EQ(Cli("track " + base + "/none.txt --out " + base + "/o3", &log), 2);
  EXPECT_EQ(Cli("track " + base + "/det.txt --set camera.fps=10 --out " + base + "/o4", &log), 2);
  for (const char* d : {"o1", "o2", "o3", "o4"}) EXPECT_FALSE(fs::exists(base + "/" + d)) << d;
}

// Frame numbers, times and classes are whole numbers within the documented bounds; a gap between
// frames costs no memory (issue 15: frames 1 and 2e9 built a row per frame in between).
TEST(TrackTest, FrameNumbersAreBoundedWholeNumbers) {
  const std::string base = ScratchDir("track_frames");
  const std::string header = "frame,time_ns,x0,y0,x1,y1,score,class\n";
  const std::string row = ",10,10,40,40,0.9,0\n";
  const struct {
    const char* name;
    std::string text;
    const char* says;
  } bad[] = {
      {"huge.csv", header + "1,0" + row + "2000000000,66666666633" + row, "frame"},
      {"huge_mot.txt", "1,-1,10,10,20,20,0.9\n3000000000,-1,10,10,20,20,0.9\n", "frame"},
      {"tiny.csv", header + "-1e300,0" + row, "frame"},
      {"fraction.csv", header + "1.5,0" + row, "frame"},
      {"hex.csv", header + "0x10,0" + row, "frame"},
      {"negative.csv", header + "-1,0" + row, "frame"},
      {"time.csv", header + "1,1e300" + row, "time_ns"},
      {"class.csv", header + "1,0,10,10,40,40,0.9,0.5\n", "class"},
  };
  int i = 0;
  for (const auto& b : bad) {
    { std::ofstream(base + "/" + b.name) << b.text; }
    std::string log;
    const std::string out = base + "/o" + std::to_string(i++);
    EXPECT_EQ(Cli("track " + base + "/" + b.name + " --out " + out, &log), 2) << b.name << log;
    EXPECT_NE(log.find(b.name + std::string(":")), std::string::npos) << log;
    EXPECT_NE(log.find(b.says), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out)) << b.name;
  }
  // The largest gap the bound allows runs frame by frame without a row per frame in memory.
  { std::ofstream(base + "/gap.csv") << header << "0,0" << row << "300000,10000000000" << row; }
  std::string log;
  ASSERT_EQ(Cli("track " + base + "/gap.csv --out " + base + "/gap", &log), 0) << log;
  EXPECT_NE(log.find("over 300001 processed frames"), std::string::npos) << log;
  // An empty frames.csv is named as such.
  { std::ofstream(base + "/frames.csv") << ""; }
  EXPECT_EQ(
      Cli("track " + base + "/gap.csv --frames " + base + "/frames.csv --out " + base + "/empty",
          &log),
      2);
  EXPECT_NE(log.find("the frames file is empty"), std::string::npos) << log;
}

// A box of any size is written as one whole row (issue 15: a 200-byte buffer cut a huge box's
// row and the next row ran into it).
TEST(TrackTest, MotRowsOfHugeBoxesAreWrittenWhole) {
  bench::MotFrameBoxes frames;
  bench::MotBox huge;
  huge.id = 1;
  huge.box = {-1e300, 0.0, 1e300, 1e300};
  bench::MotBox small;
  small.id = 2;
  small.box = {10.0, 20.0, 30.0, 60.0};
  frames[1] = {huge, small};
  frames[2] = {small};
  for (const std::string& text : {MotTrackerText(frames), MotGroundTruthText(frames)}) {
    std::istringstream in(text);
    std::vector<std::string> rows;
    for (std::string line; std::getline(in, line);) rows.push_back(line);
    ASSERT_EQ(rows.size(), 3u) << text;
    EXPECT_GT(rows[0].size(), 900u);  // 1e300 printed in full
    EXPECT_EQ(rows[0].rfind("1,1,", 0), 0u);
    EXPECT_EQ(rows[1].rfind("1,2,11.000,21.000,20.000,40.000,", 0), 0u) << rows[1];
    EXPECT_EQ(rows[2].rfind("2,2,", 0), 0u);
    EXPECT_EQ(text.back(), '\n');
  }
}

}  // namespace
}  // namespace silbench::experiments
