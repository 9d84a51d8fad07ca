#include "silbench/sim/litchi_stage.h"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

namespace silbench::sim {

struct LitchiStage::Impl {
  explicit Impl(const ClusterWorldConfig& w) : world_config(w) {}
  const ClusterWorldConfig world_config;
  bool orchard = false;
  OrchardSpec tree;  // orchard: the scenery (its clusters are `specs` too)
  std::vector<ClusterSpec> specs;
  std::vector<std::uint64_t> seeds;  // each cluster's world seed
  std::vector<std::unique_ptr<ClusterWorld>> worlds;
  std::vector<SimTime> t0;  // when each settled
  std::vector<SettleResult> settle;
  std::vector<ClusterSnapshot> poses;
  std::vector<ClusterTruth> truths;

  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // fn(c) for every cluster c, cluster c on thread c mod T; the first exception (by cluster) is
  // rethrown once all threads have finished.
  template <typename Fn>
  void ForEachCluster(std::size_t n, Fn&& fn) {
    const std::size_t t = std::min<std::size_t>(n, static_cast<std::size_t>(threads));
    if (t <= 1) {
      for (std::size_t c = 0; c < n; ++c) fn(c);
      return;
    }
    std::vector<std::exception_ptr> errors(n);
    const auto run = [&](std::size_t first) {
      for (std::size_t c = first; c < n; c += t) {
        try {
          fn(c);
        } catch (...) {
          errors[c] = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (std::size_t i = 1; i < t; ++i) pool.emplace_back(run, i);
    run(0);
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
  }

  void RequireSettled(const char* what) const {
    if (worlds.empty())
      throw std::logic_error(std::string("LitchiStage::") + what + " before Settle()");
  }
  void TakePoses() {
    for (std::size_t c = 0; c < worlds.size(); ++c) {
      poses[c] = worlds[c]->Snapshot();
      truths[c] = worlds[c]->Truth();
    }
  }
};

LitchiStage::LitchiStage(const ClusterWorldConfig& world, const OrchardConfig& orchard,
                         std::uint64_t seed)
    : impl_(std::make_unique<Impl>(world)) {
  Impl& m = *impl_;
  m.orchard = orchard.enabled;
  if (m.orchard) {
    m.tree = GenerateOrchard(orchard, world.cluster, seed);
    m.specs = m.tree.clusters;
    m.seeds = m.tree.cluster_seeds;
  } else {
    m.specs = {GenerateCluster(world.cluster, seed)};
    m.seeds = {seed};
  }
}

LitchiStage::LitchiStage(const ClusterWorldConfig& world, std::uint64_t seed)
    : LitchiStage(world, OrchardConfig{}, seed) {}

LitchiStage::~LitchiStage() = default;

void LitchiStage::SetThreads(int threads) {
  if (threads < 1) throw std::invalid_argument("LitchiStage::SetThreads: at least 1 thread");
  impl_->threads = threads;
}

const std::vector<SettleResult>& LitchiStage::Settle() {
  Impl& m = *impl_;
  if (!m.worlds.empty()) throw std::logic_error("LitchiStage::Settle() called twice");
  const std::size_t n = m.specs.size();
  m.poses.resize(n);
  m.truths.resize(n);
  std::vector<std::unique_ptr<ClusterWorld>> worlds(n);
  m.settle.resize(n);
  m.t0.resize(n);
  m.ForEachCluster(n, [&](std::size_t c) {
    worlds[c] = std::make_unique<ClusterWorld>(m.world_config, m.specs[c], m.seeds[c]);
    m.settle[c] = worlds[c]->Settle();
    m.t0[c] = worlds[c]->time();
  });
  m.worlds = std::move(worlds);
  m.TakePoses();
  return m.settle;
}

void LitchiStage::Breeze(double force_std, double time_s) {
  impl_->RequireSettled("Breeze");
  for (auto& w : impl_->worlds) w->Breeze(force_std, time_s);
}

void LitchiStage::AdvanceTo(SimTime since_settled) {
  Impl& m = *impl_;
  m.RequireSettled("AdvanceTo");
  m.ForEachCluster(m.worlds.size(),
                   [&](std::size_t c) { m.worlds[c]->StepTo(m.t0[c] + since_settled); });
  m.TakePoses();
}

bool LitchiStage::orchard() const { return impl_->orchard; }
const OrchardSpec& LitchiStage::tree() const { return impl_->tree; }
int LitchiStage::cluster_count() const { return static_cast<int>(impl_->specs.size()); }
const std::vector<ClusterSpec>& LitchiStage::specs() const { return impl_->specs; }
const std::vector<SettleResult>& LitchiStage::settle() const { return impl_->settle; }
const std::vector<ClusterSnapshot>& LitchiStage::poses() const { return impl_->poses; }
const std::vector<ClusterTruth>& LitchiStage::truths() const { return impl_->truths; }

bool LitchiStage::all_settled() const {
  impl_->RequireSettled("all_settled");
  for (const SettleResult& s : impl_->settle)
    if (!s.settled) return false;
  return true;
}

LitchiScene LitchiStage::Scene() const {
  const Impl& m = *impl_;
  m.RequireSettled("Scene");
  LitchiScene scene;
  if (m.orchard) scene.orchard = &m.tree;
  for (std::size_t c = 0; c < m.specs.size(); ++c)
    scene.clusters.push_back({&m.specs[c], &m.poses[c], &m.truths[c]});
  return scene;
}

}  // namespace silbench::sim
