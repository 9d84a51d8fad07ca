// silbench evaluate: the dataset -> detector -> tracker -> metrics chain on a small dataset, the
// same bytes twice, the tracking part reproduced by `silbench track --gt` from the det.txt it
// wrote, and bad input rejected before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int Cli(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " " + args, "evaluate_last.log", out);
}

const std::string kScene = SourceDir() + "/scenes/tube_bench.yaml";

// One small dataset per test process (48 images in 3 sequences, most in val).
std::string Dataset(const std::string& base) {
  std::string log;
  EXPECT_EQ(
      Cli("dataset " + kScene + " --images 48 --split 0.3,0.7,0 --jobs 1 --out " + base + "/ds",
          &log),
      0)
      << log;
  return base + "/ds";
}

TEST(EvaluateTest, ScoresTheDetectorAndTrackerDeterministically) {
  const std::string base = ScratchDir("evaluate_chain");
  const std::string ds = Dataset(base);
  std::string log;
  const std::string args = "evaluate " + ds + " --scene " + kScene + " --out ";
  ASSERT_EQ(Cli(args + base + "/a", &log), 0) << log;
  EXPECT_NE(log.find("AP50"), std::string::npos) << log;
  ASSERT_EQ(Cli(args + base + "/b", &log), 0) << log;
  for (const char* f : {"metrics.json", "detections_coco.json", "pr.png"}) {
    EXPECT_EQ(io::ReadFile(base + "/a/" + f), io::ReadFile(base + "/b/" + f)) << f;
  }
  const json m = json::parse(io::ReadFile(base + "/a/metrics.json"));
  const json& d = m.at("detection");
  EXPECT_GT(d.at("images").get<int>(), 0);
  EXPECT_GT(d.at("truths").get<int>(), 0);
  for (const char* k : {"precision", "recall", "ap50", "ap75", "ap50_95"}) {
    EXPECT_GE(d.at(k).get<double>(), 0.0) << k;
    EXPECT_LE(d.at(k).get<double>(), 1.0) << k;
  }
  EXPECT_GE(d.at("ap50").get<double>(), d.at("ap50_95").get<double>());
  ASSERT_EQ(d.at("visibility_buckets").size(), 4u);
  int bucket_truths = 0;
  for (const json& b : d.at("visibility_buckets")) bucket_truths += b.at("truths").get<int>();
  EXPECT_EQ(bucket_truths, d.at("truths").get<int>());  // every truth in exactly one bucket
  // The COCO results hold every detection.
  const json coco = json::parse(io::ReadFile(base + "/a/detections_coco.json"));
  EXPECT_EQ(static_cast<int>(coco.size()), d.at("detections").get<int>());
  ASSERT_FALSE(coco.empty());
  EXPECT_EQ(coco[0].at("category_id").get<int>(), 1);
  EXPECT_EQ(coco[0].at("bbox").size(), 4u);

  // Tracking: every val sequence got a det.txt and tracks, scored.
  const json& t = m.at("tracking");
  ASSERT_GE(t.at("sequences").get<int>(), 1);
  ASSERT_EQ(t.at("per_sequence").size(), t.at("sequences").get<std::size_t>());
  EXPECT_GT(t.at("gt_dets").get<int>(), 0);
  // The same sequence replayed from the det.txt evaluate wrote (at the 10 fps of the seqinfo.ini
  // beside it) scores the same.
  const json& s0 = t.at("per_sequence")[0];
  const std::string seq = s0.at("sequence").get<std::string>();
  const std::string det = base + "/a/mot/SILBENCH-val/" + seq + "/det/det.txt";
  const std::string gt = ds + "/mot/SILBENCH-val/" + seq + "/gt/gt.txt";
  ASSERT_EQ(
      Cli("track " + det + " --gt " + gt + " --scene " + kScene + " --out " + base + "/replay",
          &log),
      0)
      << log;
  const json r = json::parse(io::ReadFile(base + "/replay/tracking.json"));
  EXPECT_EQ(r.at("gt_dets"), s0.at("gt_dets"));
  EXPECT_EQ(r.at("idsw"), s0.at("idsw"));
  for (const char* k : {"mota", "idf1", "hota", "deta", "assa", "loca"}) {
    EXPECT_NEAR(r.at(k).get<double>(), s0.at(k).get<double>(), 2e-3) << k;
  }
}

TEST(EvaluateTest, BadInputExitsTwoAndWritesNothing) {
  const std::string base = ScratchDir("evaluate_bad");
  const std::string ds = Dataset(base);
  std::string log;
  const std::string out = base + "/out";
  const auto rejected = [&](const std::string& args, const std::string& why) {
    EXPECT_EQ(Cli("evaluate " + args + " --out " + out, &log), 2) << args << "\n" << log;
    EXPECT_NE(log.find(why), std::string::npos) << args << "\n" << log;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  rejected(base + " --scene " + kScene, "instances_val.json");  // not a dataset folder
  rejected(ds + " --scene " + kScene + " --split dev", "train, val or test");
  rejected(ds + " --scene " + kScene + " --buckets 0.5,0.2", "--buckets");
  rejected(ds + " --scene " + kScene + " --buckets 0.5,x", "comma-separated");
  rejected(ds + " --scene " + kScene + " --set perception.detector.kind=onnx" +
               " --set perception.detector.model=" + base + "/none.onnx",
           "model file not found");
  // A broken annotation file names the key.
  fs::create_directories(base + "/broken/annotations");
  {
    std::ofstream(base + "/broken/annotations/instances_val.json")
        << R"({"images": [{"id": 1, "file_name": "a.png"}], "annotations": [{"image_id": 2}]})";
  }
  rejected(base + "/broken --scene " + kScene, "annotations[0].image_id");
}

}  // namespace
}  // namespace silbench::experiments
