// The litchi benches' physical stage (papers 000-003): the clusters one seed gives, each released
// in its own Bullet world (ClusterWorld, private to sim) to hang and settle under gravity, and
// then, for a video, swaying in a breeze. It is to the litchi rigs what BenchWorld is to the tube
// bench: the jobs ask it for settled (or swaying) scenes and hand those to LitchiRig to render;
// no job builds a ClusterWorld itself.
//
// Two layouts: the lab's one cluster hanging in front of a backdrop (orchard.enabled false:
// GenerateCluster(world.cluster, seed), its world seeded `seed`), or an orchard tree
// (GenerateOrchard(orchard, world.cluster, seed), cluster c's world seeded by the tree's
// cluster_seeds[c]). Each cluster keeps its own clock: the time it settled at is its t0.
// Ground truth (ClusterTruth, the specs) is for metrics, drawings and dataset writers only.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/orchard.h"
#include "silbench/sim/physics/cluster_config.h"
#include "silbench/sim/physics/litchi_cluster.h"

namespace silbench::sim {

class LitchiStage {
 public:
  // Generates the clusters (pure: the same configs and seed give the same specs); nothing is
  // simulated yet. ConfigError from GenerateOrchard when the tree's anchors cannot be placed;
  // the configs must be valid (validated by the scene loader).
  LitchiStage(const ClusterWorldConfig& world, const OrchardConfig& orchard, std::uint64_t seed);
  // The lab's one cluster, whatever the scene's orchard says.
  LitchiStage(const ClusterWorldConfig& world, std::uint64_t seed);
  ~LitchiStage();
  LitchiStage(const LitchiStage&) = delete;
  LitchiStage& operator=(const LitchiStage&) = delete;

  // The clusters' worlds are independent: Settle and AdvanceTo step them on up to `threads`
  // threads (default: the machine's cores), each world on one thread from start to end, so the
  // results do not depend on the count. At least 1 (std::invalid_argument).
  void SetThreads(int threads);

  // Releases each cluster in its own world and lets it settle (ClusterWorld::Settle); the poses
  // and truths are then the settled ones. Once only (std::logic_error otherwise).
  const std::vector<SettleResult>& Settle();
  // From now on a breeze blows on every cluster (ClusterWorld::Breeze). After Settle.
  // Before Settle, this, AdvanceTo, all_settled and Scene throw std::logic_error.
  void Breeze(double force_std, double time_s);
  // Steps every cluster to `since_settled` after its own settling time and takes the poses and
  // truths of that instant (a video frame). After Settle; time only moves forward.
  // (An earlier `since_settled` steps nothing and keeps the current poses.)
  void AdvanceTo(SimTime since_settled);

  bool orchard() const;             // an orchard tree, not the lab's one cluster
  const OrchardSpec& tree() const;  // the orchard's scenery (empty in the lab)
  int cluster_count() const;
  const std::vector<ClusterSpec>& specs() const;
  const std::vector<SettleResult>& settle() const;    // empty before Settle
  const std::vector<ClusterSnapshot>& poses() const;  // the current instant's
  const std::vector<ClusterTruth>& truths() const;    // the current instant's
  bool all_settled() const;  // every cluster settled within its time limit (after Settle)

  // What the rig renders at the current instant: the clusters (pointers into this stage, valid
  // until the next AdvanceTo) and, in an orchard, its scenery.
  LitchiScene Scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::sim
