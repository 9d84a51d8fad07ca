// `silbench dataset`'s randomisation as scene keys: what a unit drew reloads its scene.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

using json = nlohmann::json;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int Dataset(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " dataset " + args, "dataset_keys_last.log", out);
}

// A unit's draws are scene keys (issue 33, point 6): the metadata names them as scene files do,
// and the scene loaded with them is the unit's (its belt speed, its tubes).
TEST(DatasetTest, TubeDrawsAreSceneKeysThatReloadTheUnit) {
  const std::string dir = ScratchDir("dataset_tube_keys") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(SourceDir() + "/scenes/tube_bench.yaml --images 2 --seed 3 --jobs 1 --out " +
                        dir + " --set dataset.frames_per_sequence=2 --split 1,0,0",
                    &log),
            0)
      << log;
  const json meta = json::parse(io::ReadFile(dir + "/meta/00000_000.json"));
  const json& set = meta.at("randomization").at("set");
  for (const char* key : {"belt.speed", "camera.exposure_ms", "camera.position", "targets.list",
                          "lighting", "belt.texture_variant", "dataset.frame_stride"}) {
    EXPECT_TRUE(set.contains(key)) << key << " in " << set.dump();
  }
  EXPECT_TRUE(meta["randomization"]["drawn"]["lighting"].contains("mode"));
  EXPECT_EQ(set["belt.speed"].get<double>(), meta["belt_speed_mps"].get<double>());
  std::vector<std::string> overrides = {"dataset.frames_per_sequence=2"};
  for (const auto& [key, value] : set.items()) {
    overrides.push_back(key + "=" + (value.is_string() ? value.get<std::string>() : value.dump()));
  }
  const bench::TubeBenchConfig c = silbench::testing::LoadBench(overrides);
  EXPECT_EQ(c.rig.world.belt.speed, set["belt.speed"].get<double>());
  ASSERT_EQ(c.rig.world.targets.list.size(), set["targets.list"].size());
  EXPECT_EQ(c.rig.world.targets.list[0].x, set["targets.list"][0]["x"].get<double>());
  EXPECT_EQ(c.rig.camera.exposure_ms, set["camera.exposure_ms"].get<double>());
}

// --set-file reaches the dataset's scene as it reaches every scene command's (it was read and
// then ignored): a bad value in it is refused naming the key, a good one shows in the frames.
TEST(DatasetTest, SetFileReachesTheScene) {
  const std::string base = ScratchDir("dataset_set_file");
  io::WriteFileAtomic(base + "/bad.yaml", "set:\n  camera.fps: -1\n");
  std::string log;
  EXPECT_EQ(Dataset(SourceDir() + "/scenes/tube_bench.yaml --images 2 --jobs 1 --set-file " + base +
                        "/bad.yaml --out " + base + "/bad",
                    &log),
            2)
      << log;
  EXPECT_NE(log.find("camera.fps"), std::string::npos) << log;
  // 60 deg instead of 90: fx = 424 / tan(30 deg) = 734.4 px in every frame's camera.
  io::WriteFileAtomic(base + "/hfov.yaml", "set:\n  camera.hfov_deg: 60\n");
  ASSERT_EQ(
      Dataset(SourceDir() + "/scenes/tube_bench.yaml --images 2 --jobs 1 --seed 3 --set-file " +
                  base + "/hfov.yaml --out " + base +
                  "/out --set dataset.frames_per_sequence=2"
                  " --split 1,0,0",
              &log),
      0)
      << log;
  const json meta = json::parse(io::ReadFile(base + "/out/meta/00000_000.json"));
  EXPECT_NEAR(meta.at("camera").at("fx").get<double>(), 424.0 / std::tan(M_PI / 6.0), 1e-6);
}

}  // namespace
}  // namespace silbench::experiments
