#include "silbench/sim/orchard.h"

#include <cmath>
#include <string>

#include "litchi_tree.h"
#include "physics/sampling.h"
#include "silbench/core/config_error.h"
#include "silbench/core/random.h"

namespace silbench::sim {
namespace {

using check::Number;
using detail::kPi;
using detail::Sampler;
using detail::Vary;

constexpr std::uint64_t kOrchardStream = 0x6f726368;  // "orch"
constexpr std::uint64_t kClusterSeedStream = 0x6f72636c;
constexpr double kTwigDiameter = 0.012, kScaffoldDiameter = 0.045;

// Cluster anchors two reaches apart: the listed ones checked, or `n` drawn on the crown's face.
std::vector<Eigen::Vector3d> PlaceAnchors(const OrchardConfig& o, double spacing, Sampler& s) {
  if (!o.anchors.empty()) {
    CheckAnchorSpacing(o, spacing);
    return o.anchors;
  }
  std::vector<Eigen::Vector3d> out;
  for (int tries = 0; tries < 5000 && static_cast<int>(out.size()) < o.clusters; ++tries) {
    const Eigen::Vector3d p = o.crown_centre + Eigen::Vector3d(s.U(-0.5, 0.5) * o.crown_width,
                                                               s.U(-0.5, 0.5) * o.crown_depth,
                                                               s.U(-0.5, 0.5) * o.crown_height);
    bool free = true;
    for (const Eigen::Vector3d& q : out) free = free && (p - q).norm() >= spacing;
    if (free) out.push_back(p);
  }
  if (static_cast<int>(out.size()) == o.clusters) return out;
  // Random placement packed itself in: cells of the crown's lattice (OrchardCapacity), drawn
  // in a random order and moved within their slack.
  const Eigen::Vector3i n = OrchardLattice(o, spacing);
  if (o.clusters > n.prod()) {
    throw ConfigError("orchard.clusters", std::to_string(o.clusters) + " clusters do not fit " +
                                              Number(spacing) +
                                              " m apart (two cluster reaches) on the crown");
  }
  const Eigen::Vector3d size(o.crown_width, o.crown_depth, o.crown_height);
  Eigen::Vector3d pitch, slack;
  for (int a = 0; a < 3; ++a) {
    pitch[a] = n[a] > 1 ? size[a] / (n[a] - 1) : 0.0;
    slack[a] = n[a] > 1 ? std::max(0.0, pitch[a] - spacing) : 0.0;
  }
  std::vector<int> cells(static_cast<std::size_t>(n.prod()));
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<int>(i);
  for (std::size_t i = cells.size(); i > 1; --i)
    std::swap(cells[i - 1], cells[static_cast<std::size_t>(s.I(0, static_cast<int>(i) - 1))]);
  out.clear();
  for (int k = 0; k < o.clusters; ++k) {
    const int c = cells[static_cast<std::size_t>(k)];
    const Eigen::Vector3i idx(c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1]));
    Eigen::Vector3d p = o.crown_centre - 0.5 * size;
    for (int a = 0; a < 3; ++a) {
      p[a] += n[a] > 1 ? idx[a] * pitch[a] + s.U(-0.5, 0.5) * slack[a] : 0.5 * size[a];
    }
    out.push_back(p);
  }
  return out;
}

void AddBackground(const OrchardConfig& o, const ClusterConfig& c, Sampler& s, OrchardSpec* spec) {
  for (int i = 0; i < o.background_trees; ++i) {
    BackgroundTree t;
    const Eigen::Vector3d foot(o.crown_centre.x() + s.U(-7.0, 7.0),
                               o.crown_centre.y() + s.U(3.0, 9.0), 0.0);
    const double crown_z = s.U(1.7, 2.5);
    t.trunk.p0_W = foot;
    t.trunk.p1_W = foot + Eigen::Vector3d(0, 0, crown_z);
    t.trunk.diameter = s.U(0.12, 0.2);
    const int blobs = s.I(6, 10);
    for (int b = 0; b < blobs; ++b) {
      const Eigen::Vector3d centre =
          foot + Eigen::Vector3d(s.U(-1.2, 1.2), s.U(-0.6, 0.6), crown_z + s.U(-0.3, 0.9));
      const double r = s.U(0.5, 0.9);
      t.blobs.emplace_back(centre, Eigen::Vector3d(r * s.U(0.9, 1.3), r, r * s.U(0.7, 1.0)));
    }
    t.color = Vary(0.75 * c.leaf_color, c.color_variation, s);
    spec->background.push_back(t);
  }
}

// The grown tree (litchi_tree.h) with its clusters on their shoots, and a row of grown trees
// behind it: fewer twigs, larger leaves (a level of detail for trees 3-9 m further away).
void GrowOrchard(const OrchardConfig& o, const ClusterConfig& cluster, std::uint64_t seed,
                 const std::vector<Eigen::Vector3d>& anchors, Sampler& s, OrchardSpec* spec) {
  spec->shoots = true;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    ClusterConfig c = cluster;
    c.anchor = anchors[i];
    spec->cluster_seeds.push_back(StreamSeed(seed, kClusterSeedStream, i));
    spec->clusters.push_back(GenerateCluster(c, spec->cluster_seeds.back()));
  }
  GrowLitchiTree(o, cluster, OrchardTreeShape(o), anchors, s, &spec->wood, &spec->leaflets);
  for (int i = 0; i < o.background_trees; ++i) {
    TreeShape t = OrchardTreeShape(o);
    const Eigen::Vector3d shift(s.U(-7.0, 7.0), s.U(3.0, 9.0), 0.0);
    t.crown_centre += shift;
    t.crown_radii *= s.U(0.85, 1.15);
    t.foot = Eigen::Vector3d(t.crown_centre.x(), t.crown_centre.y(), 0.0);
    t.twig_fraction = 0.1;
    t.leaf_scale = 3.0;
    BackgroundTree b;
    b.color = Vary(0.75 * cluster.leaf_color, cluster.color_variation, s);
    GrowLitchiTree(o, cluster, t, {}, s, &b.wood, &b.leaflets);
    spec->background.push_back(std::move(b));
  }
}

}  // namespace

void OrchardConfig::Validate() const {
  using check::InRange;
  for (std::size_t i = 0; i < anchors.size(); ++i)
    check::Vector("anchors[" + std::to_string(i) + "]", anchors[i], 100.0);
  if (anchors.size() > 64) throw ConfigError("anchors", "at most 64 clusters");
  InRange("clusters", clusters, 1, 64);
  check::Vector("crown_centre", crown_centre, 100.0);
  InRange("crown_width", crown_width, 0.1, 20.0);
  InRange("crown_height", crown_height, 0.0, 10.0);
  InRange("crown_depth", crown_depth, 0.0, 5.0);
  InRange("trunk_diameter", trunk_diameter, 0.02, 1.0);
  InRange("compound_leaves", compound_leaves, 0, 2000);
  InRange("leaflet_pairs_min", leaflet_pairs_min, 1, 6);
  InRange("leaflet_pairs_max", leaflet_pairs_max, leaflet_pairs_min, 6);
  check::RangeWithin("leaflet_length", leaflet_length, 0.01, 0.5);
  InRange("front_leaf_fraction", front_leaf_fraction, 0.0, 1.0);
  InRange("background_trees", background_trees, 0, 50);
  check::Color("ground_color", ground_color);
  check::Color("sky_color", sky_color);
  check::Color("wood_color", wood_color);
}

void CheckAnchorSpacing(const OrchardConfig& o, double spacing) {
  for (std::size_t a = 0; a < o.anchors.size(); ++a) {
    for (std::size_t b = a + 1; b < o.anchors.size(); ++b) {
      const double d = (o.anchors[a] - o.anchors[b]).norm();
      if (d < spacing) {
        throw ConfigError("orchard.anchors", "anchors " + std::to_string(a) + " and " +
                                                 std::to_string(b) + " are " + Number(d) +
                                                 " m apart; clusters need " + Number(spacing) +
                                                 " m (two cluster reaches) not to touch");
      }
    }
  }
}

Eigen::Vector3i OrchardLattice(const OrchardConfig& o, double spacing) {
  const Eigen::Vector3d size(o.crown_width, o.crown_depth, o.crown_height);
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) n[a] = 1 + static_cast<int>(std::floor(size[a] / spacing + 1e-9));
  return n;
}

int OrchardCapacity(const OrchardConfig& o, double spacing) {
  return o.anchors.empty() ? OrchardLattice(o, spacing).prod() : static_cast<int>(o.anchors.size());
}

std::pair<double, double> OrchardAnchorDepths(const OrchardConfig& o) {
  if (o.anchors.empty()) {
    return {o.crown_centre.y() - 0.5 * o.crown_depth, o.crown_centre.y() + 0.5 * o.crown_depth};
  }
  double lo = o.anchors.front().y(), hi = lo;
  for (const Eigen::Vector3d& a : o.anchors) {
    lo = std::min(lo, a.y());
    hi = std::max(hi, a.y());
  }
  return {lo, hi};
}

OrchardSpec GenerateOrchard(const OrchardConfig& o, const ClusterConfig& cluster,
                            std::uint64_t seed) {
  Sampler s(StreamSeed(seed, kOrchardStream));
  OrchardSpec spec;
  spec.ground_color = o.ground_color;
  spec.sky_color = o.sky_color;
  spec.wood_color = o.wood_color;
  const std::vector<Eigen::Vector3d> anchors = PlaceAnchors(o, 2.0 * cluster.Reach(), s);
  if (o.tree == OrchardTree::kGrown) {
    GrowOrchard(o, cluster, seed, anchors, s, &spec);
    return spec;
  }
  // The trunk behind the crown's middle; each cluster's bearing twig climbs back from its anchor
  // to a scaffold branch that joins the trunk's top.
  const Eigen::Vector3d foot(o.crown_centre.x(), o.crown_centre.y() + 0.5 * o.crown_depth + 0.4,
                             0.0);
  const Eigen::Vector3d top = foot + Eigen::Vector3d(0, 0, 0.9);
  spec.wood.push_back({foot, top, o.trunk_diameter});
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    ClusterConfig c = cluster;
    c.anchor = anchors[i];
    spec.cluster_seeds.push_back(StreamSeed(seed, kClusterSeedStream, i));
    spec.clusters.push_back(GenerateCluster(c, spec.cluster_seeds.back()));
    const Eigen::Vector3d knee =
        anchors[i] + Eigen::Vector3d(s.U(-0.1, 0.1), s.U(0.1, 0.25), s.U(0.15, 0.3));
    spec.wood.push_back({anchors[i], knee, kTwigDiameter});
    spec.wood.push_back({knee, top, kScaffoldDiameter});
  }
  for (int i = 0; i < o.compound_leaves; ++i) {
    Eigen::Vector3d base;
    Eigen::Vector3d dir;
    if (!anchors.empty() && s.U(0.0, 1.0) < o.front_leaf_fraction) {
      // In front of a cluster, hanging from its twig: the occluders the pre-positioning must see
      // through.
      const Eigen::Vector3d& a =
          anchors[static_cast<std::size_t>(s.I(0, static_cast<int>(anchors.size()) - 1))];
      base = a + Eigen::Vector3d(s.U(-0.12, 0.12), -s.U(0.02, 0.15), s.U(-0.05, 0.08));
      const double az = s.U(-kPi, kPi);
      dir = Eigen::Vector3d(std::cos(az), -0.5 * std::abs(std::sin(az)), s.U(-1.0, -0.2))
                .normalized();
    } else {
      base = o.crown_centre + Eigen::Vector3d(s.U(-0.65, 0.65) * o.crown_width,
                                              s.U(-0.3, 1.0) * o.crown_depth + 0.1,
                                              s.U(-0.6, 0.9) * o.crown_height);
      const double az = s.U(-kPi, kPi);
      dir = Eigen::Vector3d(std::cos(az), std::sin(az), s.U(-0.8, 0.3)).normalized();
    }
    AddCompoundLeaf(o, cluster, base, dir, s, &spec.leaflets);
  }
  AddBackground(o, cluster, s, &spec);
  return spec;
}

}  // namespace silbench::sim
