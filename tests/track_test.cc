// silbench track: replaying a run's own detections reproduces its tracks and PTA events exactly;
// MOTChallenge det.txt input; malformed input names file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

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

}  // namespace
}  // namespace silbench::experiments
