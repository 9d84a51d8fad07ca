#include "silbench/bench/loop/picking_truth.h"

#include <cmath>

#include "silbench/core/units.h"

namespace silbench::bench {

MidlineTruth MidlineTruthOf(const sim::ClusterViewTruth& v, const LitchiBenchConfig& config) {
  MidlineTruth m;
  const double bw = v.box_px[2] - v.box_px[0], bh = v.box_px[3] - v.box_px[1];
  m.midline_px = Eigen::Vector2d(0.5 * (v.box_px[0] + v.box_px[2]),
                                 v.box_px[1] - config.picking.midline_height * bh);
  m.deviation_deg =
      std::atan2(m.midline_px.y() - v.picking_px.y(), v.picking_px.x() - m.midline_px.x()) * 180.0 /
      kPi;
  m.type =
      std::abs(v.picking_px.x() - m.midline_px.x()) > config.scoring.type_b_offset * bw ? 'B' : 'A';
  return m;
}

}  // namespace silbench::bench
