// The ground truth of a litchi view (private to sim/src): each cluster's visible box, its
// projected picking point and its fruits' visible fractions, from the view's id image and the
// camera that took it (through its lens when it distorts). For metrics and dataset writers.
#pragma once

#include <vector>

#include "silbench/sim/litchi_rig.h"

namespace silbench::sim {

// One cluster's truth; its fruits have the ids first_fruit_id + i in `ids`.
ClusterViewTruth ViewTruth(const CameraModel& camera, const ClusterSpec& spec,
                           const ClusterSnapshot& pose, const ClusterTruth& truth,
                           int first_fruit_id, const IdImage& ids);

// Every cluster's truth in a view (without the images), fruit ids numbered over the clusters.
std::vector<ClusterViewTruth> ViewTruths(const CameraModel& camera, const LitchiScene& scene,
                                         const IdImage& ids);

// The first cluster's truth with the view's id and depth images.
ClusterViewTruth WithViewImages(const ClusterViewTruth& truth, IdImage ids, DepthImage depth);

}  // namespace silbench::sim
