// The silbench command as a user runs it: bad input exits 2 and writes nothing; a render writes
// every promised file; the same seed reproduces the output folder byte for byte.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/io/png_io.h"
#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int RunCli(const std::string& args, std::string* output = nullptr) {
  return silbench::testing::RunCapturing(std::string(SILBENCH_CLI) + " " + args, "cli_last.log",
                                         output);
}

std::map<std::string, std::string> ReadAll(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    files[e.path().filename().string()] = ss.str();
  }
  return files;
}

const std::string kScene = SourceDir() + "/scenes/tube_bench.yaml";

TEST(CliTest, HelpExplainsEveryOption) {
  std::string out;
  EXPECT_EQ(RunCli("--help", &out), 0);
  EXPECT_NE(out.find("render"), std::string::npos);
  EXPECT_EQ(RunCli("render --help", &out), 0);
  for (const char* opt : {"--frames", "--out", "--set", "--seed", "SCENE"}) {
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
  }
}

// Every file of the malformed-input corpus, through the CLI: exit 2, the file named, nothing
// written (issue 15).
TEST(CliTest, EveryCorpusFileExitsTwoNamingItAndWritesNothing) {
  const std::string base = ScratchDir("cli_corpus");
  const std::string out = base + "/out";
  const std::string gltf = SourceDir() + "/tests/data/bad_gltf";
  int files = 0;
  for (const auto& e : fs::directory_iterator(SourceDir() + "/tests/data/bad_scenes")) {
    if (e.path().extension() != ".yaml") continue;
    std::string log;
    EXPECT_EQ(RunCli("render " + e.path().string() + " --frames 1 --out " + out, &log), 2) << log;
    EXPECT_NE(log.find(e.path().filename().string()), std::string::npos) << log;
    ++files;
  }
  for (const auto& e : fs::directory_iterator(gltf)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".gltf" || name == "ok_triangle.gltf") continue;
    std::string log;
    EXPECT_EQ(
        RunCli("render " + kScene + " --frames 1 --out " + out + " --set assets_dir=" + gltf +
                   " --set belt.asset=ok_triangle.gltf --set scenery.box_asset=ok_triangle.gltf"
                   " --set targets.asset=" +
                   name,
               &log),
        2)
        << name << ": " << log;
    EXPECT_NE(log.find(name), std::string::npos) << log;
    ++files;
  }
  EXPECT_GE(files, 50);
  for (const auto& e : fs::directory_iterator(base)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(CliTest, BadInputExitsTwoAndWritesNothing) {
  const std::string base = ScratchDir("cli_bad");
  const std::string out = base + "/out";
  std::string log;
  EXPECT_EQ(RunCli("render " + SourceDir() + "/tests/data/bad_scenes/unknown_key.yaml --out " + out,
                   &log),
            2);
  EXPECT_NE(log.find("unknown_key.yaml:4: key 'belt.sped'"), std::string::npos) << log;
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --set belt.speed=1.5", &log), 2);
  EXPECT_NE(log.find("--set belt.speed=1.5"), std::string::npos) << log;
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --frames 0"), 2);
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --frames many"), 2);
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --seed -3"), 2);
  EXPECT_EQ(RunCli("render /no/such/scene.yaml --out " + out), 2);
  EXPECT_EQ(RunCli("render " + kScene), 2);  // --out is required
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --set targets.asset=missing.gltf"), 2);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(base)) ADD_FAILURE() << "left behind: " << e.path();
  // An existing, non-empty output folder is never overwritten.
  fs::create_directories(out);
  std::ofstream(out + "/keep.txt") << "mine";
  EXPECT_EQ(RunCli("render " + kScene + " --out " + out + " --frames 1"), 2);
  EXPECT_TRUE(fs::exists(out + "/keep.txt"));
}

TEST(CliTest, RenderWritesFramesGroundTruthAndIsReproducible) {
  const std::string base = ScratchDir("cli_render");
  // Tube 1 starts near the beams so that it crosses them before the frames (at about 1.8 s).
  const std::string args = "render " + kScene +
                           " --frames 3 --set belt.speed=0.7 --set targets.first_x=-0.5 --set "
                           "targets.spacing_jitter=0 --out ";
  ASSERT_EQ(RunCli(args + base + "/a"), 0);
  ASSERT_EQ(RunCli(args + base + "/b"), 0);
  ASSERT_EQ(RunCli(args + base + "/c --seed 7"), 0);
  const auto a = ReadAll(base + "/a");
  const auto b = ReadAll(base + "/b");
  const auto c = ReadAll(base + "/c");
  for (const char* f : {"frame_000000_rgb.png", "frame_000002_depth.png", "frame_000001_ids.png",
                        "frame_000002.json", "beams.csv", "laser.csv", "targets.csv",
                        "trajectory.csv", "run.json"}) {
    ASSERT_TRUE(a.count(f)) << f;
  }
  EXPECT_EQ(a.size(), 3u * 4u + 5u);
  EXPECT_TRUE(a == b) << "same seed must give byte-identical outputs";
  // Another seed changes the noise, not the (jitter-free) ground truth.
  EXPECT_TRUE(a.at("frame_000000_depth.png") != c.at("frame_000000_depth.png"));
  EXPECT_TRUE(a.at("frame_000000_ids.png") == c.at("frame_000000_ids.png"));

  const nlohmann::json j = nlohmann::json::parse(a.at("frame_000001.json"));
  for (const char* k : {"time_ns", "width", "height", "fx", "fy", "cx", "cy", "X_WC", "objects"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["X_WC"].size(), 4u);
  EXPECT_EQ(j["time_ns"].get<long long>(), 2'000'000'000LL + 33'333'333LL);
  ASSERT_FALSE(j["objects"].empty());
  const auto& o = j["objects"][0];
  for (const char* k : {"id", "class", "diameter_m", "bbox_px", "visible_fraction", "center_W"}) {
    EXPECT_TRUE(o.contains(k)) << k;
  }
  const auto depth = io::ReadPngGray16(base + "/a/frame_000000_depth.png");
  EXPECT_EQ(depth.width, 848);
  EXPECT_EQ(depth.height, 480);
  // The wall behind the belt is 2.5 m from the camera: depth in millimetres.
  EXPECT_NEAR(depth.at(424, 40), 2520, 60);
  EXPECT_EQ(a.at("beams.csv").rfind("time_ns,beam_id,state\n", 0), 0u);
  // beams.csv is in time order.
  std::istringstream beams(a.at("beams.csv"));
  std::string line;
  std::getline(beams, line);
  long long last = -1;
  int rows = 0;
  while (std::getline(beams, line)) {
    const long long t = std::stoll(line.substr(0, line.find(',')));
    EXPECT_GE(t, last) << line;
    last = t;
    ++rows;
  }
  EXPECT_EQ(rows, 4);  // tube 1 crossed both beams before the frames; tube 2 has not yet
}

TEST(CliTest, RunWritesTheBenchResults) {
  const std::string base = ScratchDir("cli_run");
  std::string log;
  EXPECT_EQ(RunCli("run " + kScene + " --out " + base + "/bad --targets 0", &log), 2);
  EXPECT_NE(log.find("--targets"), std::string::npos) << log;
  EXPECT_EQ(
      RunCli("run " + kScene + " --out " + base + "/bad --set perception.trigger.box=centre", &log),
      2);
  EXPECT_NE(log.find("perception.trigger.box"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(base + "/bad"));
  // One tube, no calibration, near the beams: a short run.
  ASSERT_EQ(RunCli("run " + kScene + " --out " + base +
                       "/r --targets 1 --video --set targets.first_x=-1.0"
                       " --set perception.calibration.passes=0",
                   &log),
            0)
      << log;
  const auto files = ReadAll(base + "/r");
  for (const char* f : {"summary.json", "targets.csv", "trace.csv", "trace.png", "tracks.csv",
                        "detections.csv", "events.csv"}) {
    EXPECT_TRUE(files.count(f)) << f;
  }
  EXPECT_TRUE(fs::exists(base + "/r/video/frame_000000.png"));
  const nlohmann::json s = nlohmann::json::parse(files.at("summary.json"));
  for (const char* k : {"ptrig", "triggered", "total", "err_mean_m", "err_std_m", "t_mean_s",
                        "false_triggers", "id_switches", "frames", "frames_dropped"}) {
    EXPECT_TRUE(s.contains(k)) << k;
  }
  EXPECT_EQ(s["total"], 1);
  EXPECT_EQ(s["triggered"], 1);
  EXPECT_EQ(files.at("trace.csv").rfind("time_ns,laser,pta,belt_speed_mps\n", 0), 0u);
  EXPECT_EQ(files.at("tracks.csv").rfind("frame,time_ns,track_id,det_x0", 0), 0u);
}

}  // namespace
}  // namespace silbench
