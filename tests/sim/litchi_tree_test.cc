// The grown litchi tree (orchard.tree: grown, sim/src/litchi_tree.h): the same seed grows the
// same tree; its wood is one connected plant (every piece starts where another ended, from the
// trunk's foot); every leaflet sits on a drawn rachis or twig, none floats; each cluster hangs at
// the end of a shoot; and it stays within the renderer's triangle budget.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "silbench/sim/orchard.h"
#include "silbench/sim/physics/cluster_config.h"

namespace silbench::sim {
namespace {

OrchardConfig Grown() {
  OrchardConfig o;
  o.enabled = true;
  o.tree = OrchardTree::kGrown;
  o.Validate();
  return o;
}

double DistanceToSegment(const Eigen::Vector3d& p, const WoodSpec& w) {
  const Eigen::Vector3d ab = w.p1_W - w.p0_W;
  const double t = std::clamp((p - w.p0_W).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (w.p0_W + t * ab - p).norm();
}

TEST(LitchiTreeTest, OneConnectedPlantWithEveryLeafOnItAndEachClusterOnAShoot) {
  const OrchardConfig o = Grown();
  const ClusterConfig c;
  const OrchardSpec a = GenerateOrchard(o, c, 5);
  const OrchardSpec b = GenerateOrchard(o, c, 5);
  ASSERT_EQ(a.wood.size(), b.wood.size());
  ASSERT_EQ(a.leaflets.size(), b.leaflets.size());
  for (std::size_t i = 0; i < a.wood.size(); ++i) ASSERT_EQ(a.wood[i].p1_W, b.wood[i].p1_W);
  for (std::size_t i = 0; i < a.leaflets.size(); ++i)
    ASSERT_EQ(a.leaflets[i].base_W, b.leaflets[i].base_W);
  EXPECT_TRUE(a.shoots);
  EXPECT_EQ(a.clusters.size(), static_cast<std::size_t>(o.clusters));
  // Every piece starts on the trunk's foot or at the end of an earlier piece (twigs, shoots and
  // rachises included).
  ASSERT_FALSE(a.wood.empty());
  EXPECT_EQ(a.wood.front().p0_W.z(), 0.0) << "the trunk stands on the ground";
  for (std::size_t i = 1; i < a.wood.size(); ++i) {
    bool joined = false;
    for (std::size_t j = 0; j < i && !joined; ++j)
      joined = (a.wood[j].p1_W - a.wood[i].p0_W).norm() < 1e-9;
    ASSERT_TRUE(joined) << "piece " << i << " floats";
  }
  // Every leaflet's base on a piece of wood (its rachis, 2.5 mm thick): none floats.
  for (std::size_t i = 0; i < a.leaflets.size(); ++i) {
    double best = 1e9;
    for (const WoodSpec& w : a.wood)
      best = std::min(best, DistanceToSegment(a.leaflets[i].base_W, w));
    ASSERT_LT(best, 1e-6) << "leaflet " << i << " floats " << best << " m from the wood";
  }
  // Each cluster's anchor ends a shoot.
  for (const ClusterSpec& k : a.clusters) {
    bool held = false;
    for (const WoodSpec& w : a.wood) held = held || (w.p1_W - k.anchor_W).norm() < 1e-9;
    EXPECT_TRUE(held) << "a cluster hangs in the air";
  }
  // The budget: the low-poly leaflet's 6 triangles (plant_assets.h), a twig's 12, a thicker
  // piece the stem's 32.
  std::size_t tris = 6 * a.leaflets.size();
  for (const WoodSpec& w : a.wood) tris += w.diameter < 0.02 ? 12 : 32;
  for (const BackgroundTree& t : a.background) tris += 6 * t.leaflets.size() + 12 * t.wood.size();
  std::printf("grown tree: %zu wood pieces, %zu leaflets, %zu background trees; %zu triangles\n",
              a.wood.size(), a.leaflets.size(), a.background.size(), tris);
  // 162 000 measured: about 110 ms a render on llvmpipe (0.7 us a triangle).
  EXPECT_LT(tris, 200000u);
  // The reference tree is unchanged by the grown one's existence: another shape altogether.
  OrchardConfig sticks = o;
  sticks.tree = OrchardTree::kSticks;
  EXPECT_FALSE(GenerateOrchard(sticks, c, 5).shoots);
}

}  // namespace
}  // namespace silbench::sim
