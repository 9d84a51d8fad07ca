// Ground truth of the picking bench that depends on how it is scored: the mid-line point P the
// simple rule predicts from the cluster's true box (picking.midline_height box heights above
// it, on its vertical mid-line), the deviation angle beta of the line from P to P' against the
// image x axis (degrees, image y up), and the scene type of paper 001: B when P' lies more than
// picking.type_b_offset box widths off the mid-line, else A. Metrics and dataset writers only.
#pragma once

#include <Eigen/Core>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::bench {

struct MidlineTruth {
  Eigen::Vector2d midline_px = Eigen::Vector2d::Zero();
  double deviation_deg = 0.0;
  char type = 'A';
};

// In the view's image pixels (the cluster's true box, P' projected); deviation_deg with y up.
// Throws nothing.
MidlineTruth MidlineTruthOf(const sim::ClusterViewTruth& view, const LitchiBenchConfig& config);

}  // namespace silbench::bench
