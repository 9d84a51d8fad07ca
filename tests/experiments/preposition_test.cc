// The orchard scene and `silbench preposition`: trees are generated from their seed with every
// cluster two reaches from the others; a scene of several clusters renders each cluster's fruits
// under their own ids, with per-cluster truth; the pre-positioning finds, pairs and ranges the
// clusters of a seeded tree at 2.8 m within the bounds stated here, and its outputs repeat byte
// for byte; bad orchard sections exit 2 and write nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/config_error.h"
#include "silbench/experiments/jobs/preposition_job.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/orchard.h"
#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ReadText;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kOrchard = SourceDir() + "/scenes/litchi_orchard.yaml";

silbench::bench::LitchiBenchConfig LoadOrchard(const std::vector<std::string>& overrides = {}) {
  silbench::bench::SceneLoadOptions o;
  o.overrides = overrides;
  return silbench::bench::LoadLitchiScene(kOrchard, o);
}

TEST(OrchardTest, TreesRepeatByTheirSeedAndClustersKeepTwoReachesApart) {
  const silbench::bench::LitchiBenchConfig c = LoadOrchard();
  const double spacing = 2.0 * c.world.cluster.Reach();
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const sim::OrchardSpec a = sim::GenerateOrchard(c.orchard, c.world.cluster, seed);
    const sim::OrchardSpec b = sim::GenerateOrchard(c.orchard, c.world.cluster, seed);
    ASSERT_EQ(a.clusters.size(), 6u);
    EXPECT_EQ(a.cluster_seeds, b.cluster_seeds);
    ASSERT_EQ(a.leaflets.size(), b.leaflets.size());
    EXPECT_GT(a.leaflets.size(), 4u * 140u);  // 2-4 pairs per compound leaf
    for (std::size_t i = 0; i < a.clusters.size(); ++i) {
      EXPECT_EQ(a.clusters[i].anchor_W, b.clusters[i].anchor_W);
      for (std::size_t j = i + 1; j < a.clusters.size(); ++j)
        EXPECT_GE((a.clusters[i].anchor_W - a.clusters[j].anchor_W).norm(), spacing - 1e-9);
    }
  }
  // Packed to the crown's capacity, placement falls back to its lattice and still holds.
  sim::OrchardConfig full = c.orchard;
  full.clusters = sim::OrchardCapacity(full, spacing);
  const sim::OrchardSpec packed = sim::GenerateOrchard(full, c.world.cluster, 7);
  ASSERT_EQ(static_cast<int>(packed.clusters.size()), full.clusters);
  for (std::size_t i = 0; i < packed.clusters.size(); ++i)
    for (std::size_t j = i + 1; j < packed.clusters.size(); ++j)
      EXPECT_GE((packed.clusters[i].anchor_W - packed.clusters[j].anchor_W).norm(), spacing - 1e-9);
  // Listed anchors are taken as they are, and checked.
  sim::OrchardConfig listed = c.orchard;
  listed.anchors = {{0.0, 2.0, 1.6}, {0.1, 2.0, 1.6}};
  EXPECT_THROW(sim::GenerateOrchard(listed, c.world.cluster, 1), ConfigError);
}

TEST(OrchardTest, PaniclesBranchAlongTheRachisAndSomeFruitsAreHalfMature) {
  const silbench::bench::LitchiBenchConfig c = LoadOrchard();
  int half_mature = 0, fruits = 0, more_stalks = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const sim::ClusterSpec s = sim::GenerateCluster(c.world.cluster, seed);
    const int stalks = static_cast<int>(s.segments.size()) - s.main_segments;
    // Primary stalks (2-3, 2 segments each) plus a rachis and its laterals.
    more_stalks += stalks > 3 * c.world.cluster.stalk_segments;
    for (const sim::FruitSpec& f : s.fruits) {
      ++fruits;
      half_mature += !f.mature;
    }
  }
  EXPECT_EQ(more_stalks, 30);
  EXPECT_GT(half_mature, 0.05 * fruits);
  EXPECT_LT(half_mature, 0.30 * fruits);
  // The lab bench's clusters keep their single fork and ripe fruit (their seeds' shapes too).
  silbench::bench::SceneLoadOptions o;
  const auto lab = silbench::bench::LoadLitchiScene(SourceDir() + "/scenes/litchi_bench.yaml", o);
  for (const sim::FruitSpec& f : sim::GenerateCluster(lab.world.cluster, 3).fruits)
    EXPECT_TRUE(f.mature);
}

TEST(OrchardTest, EachClusterOfASceneIsDrawnUnderItsOwnIds) {
  const silbench::bench::LitchiBenchConfig c =
      LoadOrchard({"orchard.clusters=3", "orchard.compound_leaves=10"});
  const sim::OrchardSpec tree = sim::GenerateOrchard(c.orchard, c.world.cluster, 5);
  std::vector<sim::ClusterSnapshot> poses;
  std::vector<sim::ClusterTruth> truths;
  for (std::size_t i = 0; i < tree.clusters.size(); ++i) {
    sim::ClusterWorld w(c.world, tree.clusters[i], tree.cluster_seeds[i]);
    poses.push_back(w.Snapshot());
    truths.push_back(w.Truth());
  }
  sim::LitchiScene scene;
  scene.orchard = &tree;
  for (std::size_t i = 0; i < tree.clusters.size(); ++i)
    scene.clusters.push_back({&tree.clusters[i], &poses[i], &truths[i]});
  sim::LitchiRig rig(c.rig, 1);
  const sim::StereoFrame f = rig.RenderStereo(scene, 1);
  ASSERT_EQ(f.left_clusters.size(), 3u);
  int first = 1, seen = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const sim::ClusterViewTruth& t = f.left_clusters[i];
    EXPECT_EQ(t.first_fruit_id, first);
    first += static_cast<int>(tree.clusters[i].fruits.size());
    EXPECT_TRUE(t.ids.data.empty());  // the images come with the first cluster's truth only
    if (!t.cluster_visible) continue;
    ++seen;
    // Its box holds its own fruits' pixels, and the stems of cluster i carry 1000 + i.
    int own = 0;
    bool stem = false;
    for (int y = 0; y < f.left_truth.ids.height; ++y) {
      for (int x = 0; x < f.left_truth.ids.width; ++x) {
        const int id = f.left_truth.ids.at(x, y);
        stem = stem || id == sim::kStemInstanceId + static_cast<int>(i);
        if (id >= t.first_fruit_id && id < first) {
          ++own;
          EXPECT_GE(x, t.box_px[0]);
          EXPECT_LT(x, t.box_px[2]);
        }
      }
    }
    EXPECT_GT(own, 0);
    EXPECT_TRUE(stem) << i;
  }
  EXPECT_GE(seen, 2);
  EXPECT_EQ(f.left_truth.ids.width, c.rig.stereo.width);
}

int Preposition(const std::string& args, std::string* out = nullptr) {
  return RunCapturing(std::string(SILBENCH_CLI) + " preposition " + args, "preposition_last.log",
                      out);
}

TEST(PrepositionJobTest, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = ScratchDir("preposition_bad");
  const std::string bad = SourceDir() + "/tests/data/bad_litchi/";
  const std::pair<const char*, const char*> cases[] = {
      {"orchard_too_many.yaml", ":3: key 'orchard.clusters': must be at most"},
      {"orchard_anchors_close.yaml", ":3: key 'orchard.anchors': anchors 0 and 1 are 0.1 m apart"},
      {"orchard_bad_anchor.yaml", ":3: key 'orchard.anchors[1]': expected a list of 3 numbers"},
      {"unknown_key.yaml", "key 'cluster.fruits_mn': unknown key"}};
  for (const auto& [file, message] : cases) {
    std::string log;
    EXPECT_EQ(Preposition(bad + file + " --out " + dir + "/out", &log), 2) << file;
    EXPECT_NE(log.find(message), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir + "/out"));
  }
  std::string log;
  EXPECT_EQ(Preposition(kOrchard + " --out " + dir + "/out --views 0", &log), 2) << log;
  EXPECT_EQ(Preposition(SourceDir() + "/scenes/litchi_bench.yaml --out " + dir + "/out", &log), 2);
  EXPECT_NE(log.find("needs an orchard: section"), std::string::npos) << log;
  EXPECT_EQ(
      Preposition(kOrchard + " --out " + dir + "/out --set preposition.detector.hue_mn=3", &log),
      2);
  EXPECT_NE(log.find("preposition.detector.hue_mn"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(PrepositionJobTest, ATreeAtThreeMetresIsRangedAndRepeatsByteForByte) {
  const std::string dir = ScratchDir("preposition_run");
  // The lab's calibration by procedure (the default): the cameras as built have tolerances and
  // lenses that the nominal geometry does not know (5 % relative error with it).
  const std::string args = kOrchard + " --views 1";
  ASSERT_EQ(Preposition(args + " --out " + dir + "/a"), 0);
  ASSERT_EQ(Preposition(args + " --out " + dir + "/b"), 0);
  for (const char* f : {"clusters.csv", "table3.md", "fruits.csv"})
    EXPECT_EQ(ReadText(dir + "/a/" + f), ReadText(dir + "/b/" + f)) << f;
  const auto config = silbench::bench::LoadLitchiScene(kOrchard);
  experiments::PrepositionJobOptions opt;
  opt.views = 1;
  std::ostringstream log;
  silbench::bench::FruitLocalisation fruits;
  const auto rows = experiments::RunPrepositionJob(config, opt, log, &fruits);
  std::map<std::string, double> m;
  for (const auto& [k, v] : experiments::PrepositionMetrics(rows)) m[k] = v;
  // Seed 1's grown tree (the default): most clusters in the left view found, half of them
  // paired (measured: 3 of 6; the crown's leaves hide the others in one image or catch the
  // template), none mismatched; the distances within 5 % of the truth at 2.8 m (measured: mean
  // 2.5 %, the worst pair 19 cm off where leaves in front of a cluster filled its template; the
  // reference tree of before gave 4 of 6 paired and a worst pair under 9 cm).
  EXPECT_GE(m["clusters"], 3);
  EXPECT_GE(m["detected_rate"], 0.6);
  EXPECT_GE(m["paired_rate"], 0.45);
  EXPECT_EQ(m["mismatched_pairs"], 0);
  EXPECT_GE(m["scored"], 3);
  EXPECT_LT(m["abs_err_m_max"], 0.25);
  EXPECT_LT(m["rel_err_mean"], 0.05);
  EXPECT_GT(m["abs_err_m_max"], 0.0);  // a measurement, not the truth
  // The RGB-D camera 2.1 m from the crown (the middle of 1.0-3.2 m for one view): fruits
  // located one by one at their own depth, over every cluster of the tree.
  std::map<std::string, double> f;
  for (const auto& [k, v] : silbench::bench::FruitMetrics(fruits)) f[k] = v;
  EXPECT_GT(fruits.fruits.size(), 20u);
  EXPECT_GT(f["fruit_located_rate_visible"], 0.25);
  EXPECT_LT(f["fruit_err_m_median"], 0.02);
  std::set<int> clusters;
  for (const auto& r : fruits.fruits) {
    if (r.located) clusters.insert(r.cluster);
    EXPECT_EQ(r.view, 0);
    EXPECT_NEAR(r.true_range_m, 2.1, 0.5);
  }
  EXPECT_GE(clusters.size(), 3u);
  for (const auto& r : rows) {
    if (r.cluster < 0 || !r.paired) continue;
    EXPECT_GT(r.true_distance_m, 2.5);
    EXPECT_LT(r.true_distance_m, 3.1);
  }
}

// The grown tree (orchard.tree: grown): its dome of leaves hides some clusters, but the clusters
// on its face are found, paired and ranged as on the reference tree.
TEST(PrepositionJobTest, AGrownTreeIsRangedToo) {
  silbench::bench::SceneLoadOptions o;
  o.overrides = {"orchard.tree=grown", "picking.stereo_calibration=nominal",
                 "stereo.imaging=ideal"};
  const auto config = silbench::bench::LoadLitchiScene(kOrchard, o);
  experiments::PrepositionJobOptions opt;
  opt.views = 1;
  std::ostringstream log;
  const auto rows = experiments::RunPrepositionJob(config, opt, log);
  std::map<std::string, double> m;
  for (const auto& [k, v] : experiments::PrepositionMetrics(rows)) m[k] = v;
  std::printf("grown tree: detected %.3f, paired %.3f, mean error %.4f m over %.0f clusters\n",
              m["detected_rate"], m["paired_rate"], m["abs_err_m_mean"], m["clusters"]);
  // Measured: 3 of 6 detected, 2 paired (the classical detector is a colour threshold; the
  // leaves hide or split the others).
  EXPECT_GE(m["detected_rate"], 0.33);
  EXPECT_GE(m["scored"], 1);
  EXPECT_LT(m["rel_err_mean"], 0.03);
}

}  // namespace
}  // namespace silbench
