// A litchi tree in an orchard row (the large-FOV pre-positioning paper's field scene): several
// clusters hanging from the tree's bearing branches, the tree's wood, compound leaves that
// occlude, background trees, ground and sky. Generated from a seed within OrchardConfig's ranges
// (pure: the same config and seed give the same spec). The clusters are litchi_cluster.h's, each
// settled in its own ClusterWorld: anchors lie at least two cluster reaches apart, so no two
// clusters can touch. The scenery (wood, leaves, trees, ground) is static and drawn only: fruits
// do not collide with the canopy's leaves.
//
// World frame as for the lab bench: z up, the ground at z = 0, the cameras look along +y.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silbench/sim/physics/cluster_config.h"
#include "silbench/sim/physics/litchi_cluster.h"

namespace silbench::sim {

// How the tree is made: grown (the default: a trunk, curving scaffolds, laterals and twigs in a
// dome crown, leaf rosettes at the twigs' tips, each cluster terminal on a leafy shoot;
// litchi_tree.h) or sticks (straight poles from one point and horizontal twigs with leaves
// scattered over the crown's face, the background trees ellipsoids: the tree as it was, kept as
// the reference).
enum class OrchardTree { kSticks, kGrown };

// The scene file's `orchard:` section.
struct OrchardConfig {
  bool enabled = false;  // the scene has an orchard: section
  OrchardTree tree = OrchardTree::kGrown;
  // Cluster anchors: the listed ones (orchard.anchors), else `clusters` drawn on the tree's
  // front face (within crown_width x crown_height around crown_centre, crown_depth deep).
  std::vector<Eigen::Vector3d> anchors;
  int clusters = 6;
  Eigen::Vector3d crown_centre{0.0, 2.0, 1.55};  // m: where the tree's front face holds fruit
  double crown_width = 2.0, crown_height = 0.8, crown_depth = 0.3;  // m
  double trunk_diameter = 0.16;                                     // m, at the ground
  int compound_leaves = 140;  // leaf groups over the crown's front face
  int leaflet_pairs_min = 2, leaflet_pairs_max = 4;
  Range leaflet_length{0.06, 0.11};   // m
  double front_leaf_fraction = 0.25;  // of the leaf groups, placed in front of a cluster
  int background_trees = 6;           // behind the tree, 3 to 9 m further along +y
  Eigen::Vector3d ground_color{0.36, 0.33, 0.24};
  Eigen::Vector3d sky_color{0.72, 0.82, 0.92};
  Eigen::Vector3d wood_color{0.36, 0.30, 0.24};

  void Validate() const;  // ConfigError: orchard.clusters, ... (keys without the section)
};

// A static piece of wood (trunk, scaffold or bearing branch): a cylinder from p0 to p1.
struct WoodSpec {
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero(), p1_W = Eigen::Vector3d::Zero();
  double diameter = 0.0;
};

// A background tree: a trunk and a crown of ellipsoid blobs (centre, radii), foliage-coloured
// (sticks), or a grown tree's wood and leaflets (grown; trunk and blobs unused).
struct BackgroundTree {
  WoodSpec trunk;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> blobs;
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  std::vector<WoodSpec> wood;
  std::vector<LeafSpec> leaflets;
};

struct OrchardSpec {
  std::vector<std::uint64_t> cluster_seeds;  // each cluster's GenerateCluster / ClusterWorld seed
  std::vector<ClusterSpec> clusters;
  std::vector<WoodSpec> wood;
  std::vector<LeafSpec> leaflets;  // of the compound leaves
  std::vector<BackgroundTree> background;
  Eigen::Vector3d ground_color = Eigen::Vector3d::Ones();
  Eigen::Vector3d sky_color = Eigen::Vector3d::Ones();
  Eigen::Vector3d wood_color = Eigen::Vector3d::Ones();
  bool shoots = false;  // grown: the clusters hang from the tree's shoots (no branch of their own)
};

// The tree of `seed`: its clusters (ClusterConfig's ranges; the anchor of each replaced by its
// place on the tree), wood, leaves and the row behind it. Throws ConfigError (orchard.anchors,
// orchard.clusters) when the anchors cannot be two reaches apart.
OrchardSpec GenerateOrchard(const OrchardConfig& orchard, const ClusterConfig& cluster,
                            std::uint64_t seed);

// ConfigError (orchard.anchors) when two listed anchors are closer than `spacing`.
// `spacing` in metres.
void CheckAnchorSpacing(const OrchardConfig& orchard, double spacing);

// How many clusters `spacing` apart the crown surely holds: its lattice of that pitch (cells per
// axis x, y, z), which generation falls back to when random placement packs itself in. The
// listed anchors' count when they are listed.
// `spacing` in metres, positive (not checked).
Eigen::Vector3i OrchardLattice(const OrchardConfig& orchard, double spacing);
int OrchardCapacity(const OrchardConfig& orchard, double spacing);

// The depth range of the anchors along +y: the listed ones, or the crown's front face.
std::pair<double, double> OrchardAnchorDepths(const OrchardConfig& orchard);

}  // namespace silbench::sim
