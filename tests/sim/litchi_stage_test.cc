// The litchi stage (sim/litchi_stage.h): the lab's one cluster or an orchard tree, each cluster
// settled in its own world exactly as a ClusterWorld of its own seed settles, then swaying in a
// breeze on its own clock; the scene it hands the rig points at its current poses.
#include "silbench/sim/litchi_stage.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace silbench::sim {
namespace {

ClusterWorldConfig Small() {
  ClusterWorldConfig c;
  c.cluster.fruits_min = 3;
  c.cluster.fruits_max = 4;
  c.Validate();
  return c;
}

OrchardConfig Tree(int clusters) {
  OrchardConfig o;
  o.enabled = true;
  o.clusters = clusters;
  o.compound_leaves = 10;
  o.background_trees = 1;
  o.Validate();
  return o;
}

TEST(LitchiStageTest, TheLabsClusterSettlesAsItsOwnWorldDoes) {
  const ClusterWorldConfig c = Small();
  LitchiStage stage(c, 5);
  ASSERT_EQ(stage.cluster_count(), 1);
  EXPECT_FALSE(stage.orchard());
  const std::vector<SettleResult>& settle = stage.Settle();

  const ClusterSpec spec = GenerateCluster(c.cluster, 5);
  ClusterWorld world(c, spec, 5);
  const SettleResult direct = world.Settle();
  ASSERT_EQ(settle.size(), 1u);
  EXPECT_EQ(settle[0].settled, direct.settled);
  EXPECT_EQ(settle[0].time, direct.time);
  EXPECT_EQ(stage.truths()[0].picking_point_W, world.Truth().picking_point_W);
  EXPECT_EQ(stage.poses()[0].fruits[0].matrix(), world.Snapshot().fruits[0].matrix());
  EXPECT_EQ(stage.all_settled(), direct.settled);

  const LitchiScene scene = stage.Scene();
  EXPECT_EQ(scene.orchard, nullptr);
  ASSERT_EQ(scene.clusters.size(), 1u);
  EXPECT_EQ(scene.clusters[0].truth, &stage.truths()[0]);
}

TEST(LitchiStageTest, AnOrchardTreeSettlesEachClusterWithItsOwnSeed) {
  const ClusterWorldConfig c = Small();
  const OrchardConfig o = Tree(2);
  LitchiStage stage(c, o, 11);
  ASSERT_TRUE(stage.orchard());
  const OrchardSpec tree = GenerateOrchard(o, c.cluster, 11);
  ASSERT_EQ(stage.cluster_count(), static_cast<int>(tree.clusters.size()));
  stage.Settle();
  for (std::size_t k = 0; k < tree.clusters.size(); ++k) {
    ClusterWorld world(c, tree.clusters[k], tree.cluster_seeds[k]);
    EXPECT_EQ(stage.settle()[k].time, world.Settle().time) << k;
    EXPECT_EQ(stage.truths()[k].fork_W, world.Truth().fork_W) << k;
  }
  EXPECT_EQ(stage.Scene().orchard, &stage.tree());
}

TEST(LitchiStageTest, ABreezeMovesTheClustersOnTheirOwnClocks) {
  LitchiStage stage(Small(), 3);
  stage.Settle();
  const Eigen::Vector3d rest = stage.truths()[0].fruit_centres[0];
  stage.Breeze(0.05, 0.5);
  stage.AdvanceTo(SecondsToSimTime(1.0));
  EXPECT_GT((stage.truths()[0].fruit_centres[0] - rest).norm(), 1e-4);

  LitchiStage again(Small(), 3);
  again.Settle();
  again.Breeze(0.05, 0.5);
  again.AdvanceTo(SecondsToSimTime(1.0));
  EXPECT_EQ(again.truths()[0].fruit_centres[0], stage.truths()[0].fruit_centres[0]);  // seeded
}

// The clusters' worlds step on several threads: the same settling and the same swaying, to the
// bit, as on one.
TEST(LitchiStageTest, ThreadsChangeNothing) {
  const auto run = [](int threads) {
    LitchiStage stage(Small(), Tree(4), 11);
    stage.SetThreads(threads);
    stage.Settle();
    stage.Breeze(0.05, 0.5);
    stage.AdvanceTo(SecondsToSimTime(0.5));
    return stage.truths();
  };
  const std::vector<ClusterTruth> one = run(1), three = run(3);
  ASSERT_EQ(one.size(), three.size());
  ASSERT_GE(one.size(), 3u);
  for (std::size_t c = 0; c < one.size(); ++c) {
    EXPECT_EQ(one[c].fruit_centres, three[c].fruit_centres) << c;
    EXPECT_EQ(one[c].picking_point_W, three[c].picking_point_W) << c;
  }
  LitchiStage stage(Small(), 1);
  EXPECT_THROW(stage.SetThreads(0), std::invalid_argument);
}

TEST(LitchiStageTest, NothingMovesBeforeItSettles) {
  LitchiStage stage(Small(), 1);
  EXPECT_THROW(stage.AdvanceTo(0), std::logic_error);
  EXPECT_THROW(stage.Breeze(0.1, 1.0), std::logic_error);
  EXPECT_THROW(stage.Scene(), std::logic_error);
  stage.Settle();
  EXPECT_THROW(stage.Settle(), std::logic_error);
}

}  // namespace
}  // namespace silbench::sim
