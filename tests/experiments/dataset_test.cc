// silbench dataset / verify: labels equal their masks, the formats agree, visibility rules,
// augmentations keep labels consistent, determinism across workers, and verify catches changes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "silbench/experiments/dataset/dataset_labels.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/tube_bench_rig.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int Dataset(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " dataset " + args, "dataset_last.log", out);
}

// A small tube dataset: 3 sequences of 4 frames, random augmentations at high probability.
std::string TubeArgs(const std::string& out, int jobs) {
  return SourceDir() + "/scenes/tube_bench.yaml --images 12 --seed 7 --jobs " +
         std::to_string(jobs) + " --out " + out +
         " --set dataset.frames_per_sequence=4 --set dataset.augment.copy_cut.probability=0.6"
         " --set dataset.augment.motion_blur.probability=0.5 --split 0.6,0.2,0.2";
}

struct Box {
  int x0, y0, x1, y1;
};

// The tight box of the mask pixels whose id is in `ids`; x1/y1 are edges.
Box MaskBox(const Image<std::uint16_t>& mask, const std::set<int>& ids, int* pixels) {
  Box b{mask.width, mask.height, -1, -1};
  *pixels = 0;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      if (!ids.count(mask.at(x, y))) continue;
      ++*pixels;
      b.x0 = std::min(b.x0, x);
      b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x + 1);
      b.y1 = std::max(b.y1, y + 1);
    }
  }
  return b;
}

// Checks every image of a dataset: YOLO lines valid and equal to the masks' tight boxes, COCO
// agreeing with YOLO (box, category, RLE pixel count), tube boxes inside the projected truth box.
void CheckLabels(const std::string& dir, int classes, int* checked) {
  std::map<std::string, json> coco_by_file;
  std::map<int, std::vector<json>> anns;
  for (const char* split : {"train", "val", "test"}) {
    const std::string path = dir + "/annotations/instances_" + split + ".json";
    if (!fs::exists(path)) continue;
    const json coco = json::parse(io::ReadFile(path));
    ASSERT_EQ(coco["categories"].size(), static_cast<std::size_t>(classes));
    for (const json& im : coco["images"])
      coco_by_file[std::string(split) + "/" + im["file_name"].get<std::string>()] = im;
    for (const json& a : coco["annotations"]) anns[a["image_id"].get<int>()].push_back(a);
  }
  for (const auto& e : fs::directory_iterator(dir + "/meta")) {
    const json meta = json::parse(io::ReadFile(e.path().string()));
    const std::string name = e.path().stem().string();
    const std::string split = meta["split"];
    const auto mask = io::ReadPngGray16(dir + "/" + meta["mask"].get<std::string>());
    const int w = meta["width"], h = meta["height"];
    ASSERT_EQ(mask.width, w);
    std::ifstream in(dir + "/labels/" + split + "/" + name + ".txt");
    std::vector<std::vector<double>> lines;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::vector<double> v;
      double x;
      while (ls >> x) v.push_back(x);
      ASSERT_EQ(v.size(), 5u) << name << ": " << line;
      ASSERT_EQ(v[0], std::floor(v[0]));
      ASSERT_GE(v[0], 0);
      ASSERT_LT(v[0], classes);
      for (int i = 1; i < 5; ++i) {
        ASSERT_GE(v[i], 0.0) << name;
        ASSERT_LE(v[i], 1.0) << name;
      }
      lines.push_back(v);
    }
    const json& image = coco_by_file.at(split + "/" + name + ".png");
    const std::vector<json>& image_anns = anns[image["id"].get<int>()];
    std::size_t k = 0;
    for (const json& o : meta["objects"]) {
      const std::string status = o["status"];
      if (status != "kept" && status != "flagged") {
        EXPECT_FALSE(o.contains("rle"));
        continue;
      }
      ASSERT_LT(k, lines.size()) << name << ": fewer label lines than written objects";
      std::set<int> ids;
      for (int id : o["instance_ids"]) ids.insert(id);
      int pixels = 0;
      const Box b = MaskBox(mask, ids, &pixels);
      ASSERT_GT(pixels, 0) << name;
      EXPECT_EQ(pixels, o["visible_pixels"].get<int>());
      const std::vector<double>& v = lines[k];
      EXPECT_EQ(static_cast<int>(v[0]), o["class_id"].get<int>());
      // Six decimals of a normalised coordinate: well within a hundredth of a pixel.
      EXPECT_NEAR((v[1] - 0.5 * v[3]) * w, b.x0, 0.01) << name;
      EXPECT_NEAR((v[1] + 0.5 * v[3]) * w, b.x1, 0.01) << name;
      EXPECT_NEAR((v[2] - 0.5 * v[4]) * h, b.y0, 0.01) << name;
      EXPECT_NEAR((v[2] + 0.5 * v[4]) * h, b.y1, 0.01) << name;
      if (o.contains("projected_box")) {  // tubes: the mask lies inside the projected silhouette
        const json& p = o["projected_box"];
        EXPECT_GE(b.x0, p[0].get<double>() - 1.0);
        EXPECT_GE(b.y0, p[1].get<double>() - 1.0);
        EXPECT_LE(b.x1, p[2].get<double>() + 1.0);
        EXPECT_LE(b.y1, p[3].get<double>() + 1.0);
      }
      ASSERT_LT(k, image_anns.size()) << name;
      const json& a = image_anns[k];
      EXPECT_EQ(a["category_id"].get<int>(), o["class_id"].get<int>() + 1);
      EXPECT_EQ(a["bbox"][0].get<int>(), b.x0);
      EXPECT_EQ(a["bbox"][1].get<int>(), b.y0);
      EXPECT_EQ(a["bbox"][2].get<int>(), b.x1 - b.x0);
      EXPECT_EQ(a["bbox"][3].get<int>(), b.y1 - b.y0);
      EXPECT_EQ(a["area"].get<int>(), pixels);
      EXPECT_EQ(a["iscrowd"].get<int>(), status == "flagged" ? 1 : 0);
      // The RLE decodes (column-major, background first) to exactly the object's mask pixels.
      const auto runs = DecompressRle(a["segmentation"]["counts"].get<std::string>());
      EXPECT_EQ(a["segmentation"]["size"][0].get<int>(), h);
      std::uint64_t at = 0, wrong = 0;
      for (std::size_t i = 0; i < runs.size(); ++i) {
        for (std::uint32_t j = 0; j < runs[i]; ++j, ++at) {
          const int x = static_cast<int>(at / h), y = static_cast<int>(at % h);
          if (x >= w) break;
          wrong += (ids.count(mask.at(x, y)) > 0) != (i % 2 == 1);
        }
      }
      EXPECT_EQ(at, static_cast<std::uint64_t>(w) * h) << name;
      EXPECT_EQ(wrong, 0u) << name;
      ++k;
      ++*checked;
    }
    EXPECT_EQ(k, lines.size()) << name << ": label lines without an object";
    EXPECT_EQ(k, image_anns.size()) << name;
  }
}

TEST(DatasetTest, TubeLabelsEqualMasksAndFormatsAgree) {
  const std::string dir = ScratchDir("dataset_tube") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(TubeArgs(dir, 2), &log), 0) << log;
  int checked = 0;
  CheckLabels(dir, 1, &checked);
  EXPECT_GT(checked, 20);
  // data.yaml, split layout, MOTChallenge sequences.
  const std::string yaml = io::ReadFile(dir + "/data.yaml");
  EXPECT_NE(yaml.find("train: images/train"), std::string::npos);
  EXPECT_NE(yaml.find("nc: 1"), std::string::npos);
  EXPECT_NE(yaml.find("0: \"tube\""), std::string::npos);
  EXPECT_NE(yaml.find("val: images/val"), std::string::npos);
  int sequences = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/mot")) {
    if (e.path().filename() != "seqinfo.ini") continue;
    ++sequences;
    const std::string ini = io::ReadFile(e.path().string());
    EXPECT_NE(ini.find("seqLength=4"), std::string::npos) << ini;
    EXPECT_NE(ini.find("frameRate=10"), std::string::npos) << ini;
    const std::string gt = io::ReadFile((e.path().parent_path() / "gt/gt.txt").string());
    std::istringstream gs(gt);
    std::string row;
    int rows = 0;
    while (std::getline(gs, row)) {
      int frame, id, x, y, bw, bh, conf, cls;
      double vis;
      ASSERT_EQ(std::sscanf(row.c_str(), "%d,%d,%d,%d,%d,%d,%d,%d,%lf", &frame, &id, &x, &y, &bw,
                            &bh, &conf, &cls, &vis),
                9)
          << row;
      EXPECT_GE(frame, 1);
      EXPECT_LE(frame, 4);
      EXPECT_EQ(cls, 1);
      EXPECT_GE(x, 1);
      EXPECT_GT(bw, 0);
      ++rows;
    }
    EXPECT_GT(rows, 4);
    // Each class-1 row is a labelled tube of that frame, its box the label's (1-based).
    const int unit = std::stoi(e.path().parent_path().filename().string().substr(3));
    std::istringstream again(gt);
    while (std::getline(again, row)) {
      int frame, id, x, y, bw, bh, conf, cls;
      double vis;
      std::sscanf(row.c_str(), "%d,%d,%d,%d,%d,%d,%d,%d,%lf", &frame, &id, &x, &y, &bw, &bh, &conf,
                  &cls, &vis);
      char name[32];
      std::snprintf(name, sizeof name, "%05d_%03d", unit, frame - 1);
      const json meta = json::parse(io::ReadFile(dir + "/meta/" + name + ".json"));
      bool found = false;
      for (const json& o : meta["objects"]) {
        if (o["tube_id"] != id || !o.contains("bbox")) continue;
        found = true;
        EXPECT_EQ(o["bbox"][0].get<int>() + 1, x);
        EXPECT_EQ(o["bbox"][1].get<int>() + 1, y);
        EXPECT_EQ(o["bbox"][2].get<int>(), bw);
        EXPECT_EQ(cls, o["status"] == "kept" ? 1 : 8) << row;
      }
      EXPECT_TRUE(found) << row;
    }
    EXPECT_TRUE(fs::exists(e.path().parent_path() / "img1/000004.png"));
  }
  EXPECT_EQ(sequences, 3);
  EXPECT_TRUE(fs::exists(dir + "/mot/seqmaps/SILBENCH-train.txt"));
}

TEST(DatasetTest, LitchiLabelsEqualMasks) {
  const std::string dir = ScratchDir("dataset_litchi") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(SourceDir() + "/scenes/litchi_bench.yaml --images 2 --jobs 1 --out " + dir +
                        " --set dataset.stem_class=true --set dataset.camera=left"
                        " --set dataset.randomize.occluders.max=0 --split 1,0,0",
                    &log),
            0)
      << log;
  int checked = 0;
  CheckLabels(dir, 3, &checked);
  EXPECT_GE(checked, 6);  // fruits, the cluster and the stem in two views
  const std::string yaml = io::ReadFile(dir + "/data.yaml");
  EXPECT_NE(yaml.find("1: \"cluster\""), std::string::npos);
  EXPECT_NE(yaml.find("val: images/train"), std::string::npos);  // Ultralytics needs a val
  EXPECT_FALSE(fs::exists(dir + "/images/val"));
}

// An orchard tree: every cluster's fruits, the cluster and its stems labelled (their boxes are
// their masks' pixels), fruits numbered over the tree, and the same seed writes the same bytes.
TEST(DatasetTest, OrchardTreesLabelEveryClusterAndRepeat) {
  const std::string base = ScratchDir("dataset_orchard");
  const std::string args = SourceDir() +
                           "/scenes/litchi_orchard.yaml --images 1 --jobs 1 --split 1,0,0"
                           " --set orchard.clusters=3 --set orchard.compound_leaves=40"
                           " --set dataset.randomize.occluders.max=0 --out ";
  std::string log;
  ASSERT_EQ(Dataset(args + base + "/a", &log), 0) << log;
  ASSERT_EQ(Dataset(args + base + "/b", &log), 0) << log;
  EXPECT_EQ(io::ReadFile(base + "/a/manifest.json"), io::ReadFile(base + "/b/manifest.json"));
  int checked = 0;
  CheckLabels(base + "/a", 3, &checked);
  const json meta = json::parse(io::ReadFile(base + "/a/meta/00000_000.json"));
  std::set<int> clusters_with_stem, fruit_ids;
  int cluster_labels = 0;
  for (const auto& o : meta["objects"]) {
    if (o["status"] != "kept") continue;
    if (o["class"] == "cluster") ++cluster_labels;
    if (o["class"] == "stem") clusters_with_stem.insert(o["cluster"].get<int>());
    if (o["class"] == "fruit") fruit_ids.insert(o["instance_ids"][0].get<int>());
  }
  EXPECT_GE(cluster_labels, 2) << meta.dump();
  EXPECT_GE(clusters_with_stem.size(), 2u);
  ASSERT_FALSE(fruit_ids.empty());
  EXPECT_GT(*fruit_ids.rbegin(), 12);  // ids run on past the first cluster's (at most 12) fruits
  EXPECT_EQ(meta["clusters"], 3);
  EXPECT_EQ(meta["tree"], 0);
}

// Maturity classes (fruit-track's learned detector's): a fruit is ripe_fruit (0) exactly when the
// tree's truth says mature, half_mature_fruit (1) otherwise; the cluster is class 2.
TEST(DatasetTest, OrchardMaturityClassesFollowTheFruitsTruth) {
  const std::string dir = ScratchDir("dataset_maturity") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(SourceDir() +
                        "/scenes/litchi_orchard.yaml --images 1 --jobs 1 --split 1,0,0"
                        " --set orchard.clusters=3 --set orchard.compound_leaves=40"
                        " --set cluster.half_mature_fraction=0.5 --set dataset.stem_class=false"
                        " --set dataset.maturity_classes=true --out " +
                        dir,
                    &log),
            0)
      << log;
  const std::string yaml = io::ReadFile(dir + "/data.yaml");
  EXPECT_NE(yaml.find("0: \"ripe_fruit\"\n  1: \"half_mature_fruit\"\n  2: \"cluster\""),
            std::string::npos)
      << yaml;
  int checked = 0;
  CheckLabels(dir, 3, &checked);
  const json meta = json::parse(io::ReadFile(dir + "/meta/00000_000.json"));
  int ripe = 0, half = 0, clusters = 0;
  for (const auto& o : meta["objects"]) {
    if (o["status"] != "kept") continue;
    if (o.contains("mature")) {
      const bool mature = o["mature"].get<bool>();
      EXPECT_EQ(o["class_id"].get<int>(), mature ? 0 : 1) << o.dump();
      EXPECT_EQ(o["class"], mature ? "ripe_fruit" : "half_mature_fruit");
      (mature ? ripe : half) += 1;
    } else {
      EXPECT_EQ(o["class_id"].get<int>(), 2) << o.dump();
      ++clusters;
    }
  }
  EXPECT_GT(ripe, 0);
  EXPECT_GT(half, 0);
  EXPECT_GE(clusters, 2);
}

// Same seed: byte-identical with 1 or 2 workers; another seed: different images.
TEST(DatasetTest, SameSeedSameBytesWithAnyWorkerCount) {
  const std::string base = ScratchDir("dataset_determinism");
  std::string log;
  ASSERT_EQ(Dataset(TubeArgs(base + "/a", 1), &log), 0) << log;
  ASSERT_EQ(Dataset(TubeArgs(base + "/b", 2), &log), 0) << log;
  const std::string ma = io::ReadFile(base + "/a/manifest.json");
  EXPECT_EQ(ma, io::ReadFile(base + "/b/manifest.json"));
  const json files = json::parse(ma)["files"];
  EXPECT_GT(files.size(), 60u);
  for (const auto& [rel, sha] : files.items()) {
    ASSERT_EQ(io::ReadFile(base + "/a/" + rel), io::ReadFile(base + "/b/" + rel)) << rel;
  }
  std::string other = TubeArgs(base + "/c", 2);
  other.replace(other.find("--seed 7"), 8, "--seed 8");
  ASSERT_EQ(Dataset(other, &log), 0) << log;
  const auto first = [&](const std::string& d) {  // unit 0's first image, in whichever split
    for (const char* split : {"train", "val", "test"}) {
      const std::string p = d + "/images/" + split + "/00000_000.png";
      if (fs::exists(p)) return io::ReadFile(p);
    }
    return std::string();
  };
  ASSERT_FALSE(first(base + "/a").empty());
  EXPECT_NE(first(base + "/a"), first(base + "/c"));
}

TEST(DatasetTest, VerifyCatchesModifiedMissingAndExtraFiles) {
  const std::string dir = ScratchDir("dataset_verify") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(TubeArgs(dir, 2), &log), 0) << log;
  const std::string verify = std::string(SILBENCH_CLI) + " verify " + dir;
  ASSERT_EQ(RunCapturing(verify, "verify.log", &log), 0) << log;
  // Ultralytics' label caches (written when it trains on the folder) are not a change ...
  { std::ofstream(dir + "/labels/train.cache") << "cache"; }
  ASSERT_EQ(RunCapturing(verify, "verify.log", &log), 0) << log;
  EXPECT_NE(log.find("ignored: labels/train.cache"), std::string::npos) << log;
  // ... but a .cache file anywhere else is.
  { std::ofstream(dir + "/images/train.cache") << "cache"; }
  EXPECT_EQ(RunCapturing(verify, "verify.log", &log), 1) << log;
  EXPECT_NE(log.find("unexpected: images/train.cache"), std::string::npos) << log;
  fs::remove(dir + "/images/train.cache");
  const json files = json::parse(io::ReadFile(dir + "/manifest.json"))["files"];
  std::string label;
  for (const auto& [rel, sha] : files.items()) {
    if (rel.rfind("labels/train/", 0) == 0) label = rel;
  }
  ASSERT_FALSE(label.empty());
  {
    std::ofstream f(dir + "/" + label, std::ios::app);
    f << "0 0.5 0.5 0.1 0.1\n";
  }
  EXPECT_EQ(RunCapturing(verify, "verify.log", &log), 1);
  EXPECT_NE(log.find("modified: " + label), std::string::npos) << log;
  fs::remove(dir + "/data.yaml");
  { std::ofstream(dir + "/images/train/extra.png") << "x"; }
  EXPECT_EQ(RunCapturing(verify, "verify.log", &log), 1);
  EXPECT_NE(log.find("missing: data.yaml"), std::string::npos) << log;
  EXPECT_NE(log.find("unexpected: images/train/extra.png"), std::string::npos) << log;
  EXPECT_EQ(
      RunCapturing(std::string(SILBENCH_CLI) + " verify " + dir + "/nope", "verify.log", &log), 2);
}

TEST(DatasetTest, BadInputExitsTwoAndWritesNothing) {
  const std::string base = ScratchDir("dataset_bad");
  const std::string scene = SourceDir() + "/scenes/tube_bench.yaml";
  std::string log;
  EXPECT_EQ(Dataset(scene + " --images 4 --out " + base + "/a --split 0.5,0.5", &log), 2);
  EXPECT_NE(log.find("--split"), std::string::npos) << log;
  EXPECT_EQ(Dataset(scene + " --images 0 --out " + base + "/b", &log), 2);
  EXPECT_NE(log.find("--images"), std::string::npos) << log;
  EXPECT_EQ(
      Dataset(scene + " --images 4 --out " + base + "/c --set dataset.low_visibility=hide", &log),
      2);
  EXPECT_NE(log.find("dataset.low_visibility"), std::string::npos) << log;
  EXPECT_EQ(Dataset(scene + " --images 4 --out " + base + "/d --set dataset.camera=left", &log), 2);
  EXPECT_NE(log.find("dataset.camera"), std::string::npos) << log;
  EXPECT_EQ(Dataset(scene + " --images 4 --out " + base +
                        "/e --set dataset.randomize.lighting.modes=[sunny,foggy]",
                    &log),
            2);
  EXPECT_NE(log.find("foggy"), std::string::npos) << log;
  // An invalid range given on the command line is reported at its --set argument.
  EXPECT_EQ(Dataset(scene + " --images 4 --out " + base +
                        "/f --set dataset.randomize.targets.diameter=[0.1,0.05]",
                    &log),
            2);
  EXPECT_NE(log.find("--set dataset.randomize.targets.diameter=[0.1,0.05]"), std::string::npos)
      << log;
  for (const char* d : {"a", "b", "c", "d", "e", "f"})
    EXPECT_FALSE(fs::exists(base + "/" + d)) << d;
  EXPECT_EQ(std::distance(fs::directory_iterator(base), fs::directory_iterator{}), 0);
}

// In an expanded dataset the copy-cut variant's labels never see more than the original's, and
// the grey rectangles in its meta are empty in its mask.
TEST(DatasetTest, CopyCutVariantLabelsFollowTheRectangles) {
  const std::string dir = ScratchDir("dataset_expand") + "/out";
  std::string log;
  ASSERT_EQ(Dataset(SourceDir() + "/scenes/tube_bench.yaml --images 10 --jobs 2 --out " + dir +
                        " --set dataset.frames_per_sequence=2 --set dataset.augment.mode=expand"
                        " --set dataset.augment.copy_cut.size=[0.3,0.5] --split 1,0,0"
                        " --set dataset.low_visibility=flag",
                    &log),
            0)
      << log;
  int cuts = 0, shrunk = 0;
  for (const auto& e : fs::directory_iterator(dir + "/meta")) {
    const std::string name = e.path().stem().string();
    if (name.size() < 4 || name.substr(name.size() - 4) != "_cut") continue;
    ++cuts;
    const json cut = json::parse(io::ReadFile(e.path().string()));
    const json orig =
        json::parse(io::ReadFile(dir + "/meta/" + name.substr(0, name.size() - 4) + ".json"));
    ASSERT_EQ(cut["augmentations"][0]["kind"], "copy_cut");
    const auto mask = io::ReadPngGray16(dir + "/" + cut["mask"].get<std::string>());
    const auto rgb = io::ReadPngRgb8(dir + "/" + cut["image"].get<std::string>());
    const auto orig_mask = io::ReadPngGray16(dir + "/" + orig["mask"].get<std::string>());
    int hidden = 0;
    for (const json& r : cut["augmentations"][0]["rects"]) {
      const int x0 = r["x"], y0 = r["y"], x1 = x0 + r["w"].get<int>(), y1 = y0 + r["h"].get<int>();
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
          ASSERT_EQ(mask.at(x, y), 0) << name;
          ASSERT_EQ(rgb.at(x, y, 0), r["grey"].get<int>()) << name;
          hidden += orig_mask.at(x, y) != 0;
        }
      }
    }
    EXPECT_GT(hidden, 0) << name << ": the rectangles hid nothing; the test proves little";
    ASSERT_EQ(cut["objects"].size(), orig["objects"].size());
    for (std::size_t i = 0; i < cut["objects"].size(); ++i) {
      const int a = orig["objects"][i]["visible_pixels"], b = cut["objects"][i]["visible_pixels"];
      EXPECT_LE(b, a);
      if (b < a) ++shrunk;
      if (cut["objects"][i]["status"] == "flagged") {
        EXPECT_TRUE(cut["objects"][i]["visible_fraction"].get<double>() < 0.1 || b < 16);
      }
    }
  }
  EXPECT_EQ(cuts, 2);
  EXPECT_GT(shrunk, 0);
  int checked = 0;
  CheckLabels(dir, 1, &checked);
}

// A renderer reused for a new rig (as dataset workers do) draws exactly what a fresh one draws.
TEST(DatasetTest, ReusedRendererDrawsLikeANewOne) {
  bench::TubeBenchConfig a = silbench::testing::LoadBench({"belt.speed=0.3"});
  bench::TubeBenchConfig b = silbench::testing::LoadBench({"belt.speed=0.7", "scenery.wall_y=1.2"});
  b.rig.scenery.texture_variant = 99;
  b.rig.world.targets.texture_variant = 5;
  const sim::RenderSize size = sim::TubeBenchRenderSize(a.rig.camera);
  sim::render::Renderer shared(size.width, size.height);
  {
    sim::TubeBenchRig first(a.rig, a.seed, &shared);
    first.NextFrame();
  }
  sim::TubeBenchRig reused(b.rig, b.seed, &shared);
  sim::TubeBenchRig fresh(b.rig, b.seed);
  for (int i = 0; i < 3; ++i) {
    const sim::RigFrame x = reused.NextFrame(), y = fresh.NextFrame();
    ASSERT_EQ(x.sensor.rgb.data, y.sensor.rgb.data) << "frame " << i;
    ASSERT_EQ(x.sensor.depth.data, y.sensor.depth.data);
    ASSERT_EQ(x.truth.ids.data, y.truth.ids.data);
  }
}

}  // namespace
}  // namespace silbench::experiments
