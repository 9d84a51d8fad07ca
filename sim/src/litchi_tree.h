// A litchi tree grown from a seed (orchard.tree: grown; private to sim/src): a short tapering
// trunk, three to five scaffold limbs that curve up and out, laterals along them and twigs along
// those, each twig ending in a rosette of pinnate compound leaves, all inside a dome-shaped crown
// behind the orchard's crown face; each cluster hangs terminal on a leafy bearing shoot that
// grows out of the nearest branch towards its anchor. Wood is drawn as short uniform pieces whose
// diameter steps down along each branch (a taper): every piece starts where its parent piece
// ended, and every leaflet's base lies on a twig or a shoot.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "physics/sampling.h"
#include "silbench/sim/orchard.h"

namespace silbench::sim {

// The shape of one tree: where its crown is and how much of it to grow.
struct TreeShape {
  Eigen::Vector3d foot = Eigen::Vector3d::Zero();          // the trunk's foot on the ground
  Eigen::Vector3d crown_centre = Eigen::Vector3d::Zero();  // the dome's centre
  Eigen::Vector3d crown_radii{1.4, 1.0, 1.1};              // m, x (along the row), y, z
  double trunk_diameter = 0.16;                            // m, at the foot
  double twig_fraction = 1.0;  // of the twigs grown (a background tree's fewer)
  double leaf_scale = 1.0;     // of the leaflets' size (a background tree's larger ones)
};

// The crown of the orchard's own tree: a dome whose front reaches just before the crown face.
TreeShape OrchardTreeShape(const OrchardConfig& orchard);

// Grows the tree: wood and leaflets appended; `anchors` get bearing shoots (none for a
// background tree).
void GrowLitchiTree(const OrchardConfig& orchard, const ClusterConfig& cluster,
                    const TreeShape& shape, const std::vector<Eigen::Vector3d>& anchors,
                    detail::Sampler& s, std::vector<WoodSpec>* wood,
                    std::vector<LeafSpec>* leaflets);

// A compound (paripinnate) leaf at `base` along `dir`: leaflet pairs along its rachis, leaflets
// `scale` times the configured length.
void AddCompoundLeaf(const OrchardConfig& orchard, const ClusterConfig& cluster,
                     const Eigen::Vector3d& base, const Eigen::Vector3d& dir, detail::Sampler& s,
                     std::vector<LeafSpec>* out, double scale = 1.0);

}  // namespace silbench::sim
