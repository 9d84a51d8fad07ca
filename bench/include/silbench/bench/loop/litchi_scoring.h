// How the litchi benches are scored (ground truth meets the stack's output; metrics only):
// a picking point against the true P' (PickingRecord, the fault-tolerant cut, the per-method
// metrics of summary.json) and the RGB-D fruit localisation against each true fruit
// (FruitRecord, the instance matching and its metrics). Used by `silbench picking`,
// `preposition` and `check`; statistics are core/statistics.h's.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/perception/picking/fruit_instances.h"
#include "silbench/perception/picking/picking_config.h"
#include "silbench/perception/picking/structure_depth.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::bench {

struct PickingRecord {
  int cluster = 0;
  std::uint64_t seed = 0;
  int fruits = 0;
  bool settled = false;
  double settle_time_s = 0.0;
  char type = 'A';
  double deviation_deg = 0.0;
  perception::PickingMethod method = perception::PickingMethod::kKmeansHarris;
  bool found = false;
  std::string failure;
  double pred_u = 0, pred_v = 0, true_u = 0, true_v = 0, err_px = -1;
  bool stereo_matched = false;
  double pred_x = 0, pred_y = 0, pred_z = 0, true_x = 0, true_y = 0, true_z = 0, err_m = -1;
  double true_range_m = 0;  // the true point's distance from the left camera
  bool within_r1 = false, within_r2 = false;
  // The fault-tolerant cut (PickingScoringConfig::second_cut_stroke): 1 the first cut at P
  // picked the cluster, 2 the second one did, 0 neither (or no 3D point).
  int cut = 0;
  bool rgbd_found = false;
  double rgbd_err_m = -1;
  perception::DepthSource rgbd_depth_source = perception::DepthSource::kNone;
  char pred_type = 0;  // the method's own A / B (normals), 0 when it does not classify
};

// One true fruit of a cluster and its RGB-D localisation (fruit_instances.h: the classical
// instance split of the cluster's fruit region on the RGB-D image, each fruit's centre from its
// own depth plus the radius offset), matched to the truth in the image (the true centre nearest
// to an instance's centre, within its radius, one to one).
struct FruitRecord {
  int view = -1;  // the pre-positioning's view (tree); -1 on the lab bench
  int cluster = 0;
  int fruit = 0;  // index in the cluster
  double true_x = 0, true_y = 0, true_z = 0;
  double true_range_m = 0;      // from the RGB-D camera
  double visible_fraction = 0;  // of its projected disc, on the RGB-D image
  bool located = false;
  double pred_x = 0, pred_y = 0, pred_z = 0, err_m = -1;
};

// What the fruit localisation found over the clusters: the true fruits, and the instances that
// matched none (false fruits: a leaf, a split of one fruit in two).
struct FruitLocalisation {
  std::vector<FruitRecord> fruits;
  int false_fruits = 0;
  int clusters = 0;
};

// A true fruit the RGB-D fruit localisation is scored against.
struct TrueFruit {
  int cluster = 0, fruit = 0;
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  double visible_fraction = 0.0;  // of its projected disc, on the RGB-D image
};

// Matches the instances found on an RGB-D view to the true fruits in the image (the true centre
// nearest to an instance's centre, within its radius, one to one), locates each matched one
// from its own depth plus `radius_offset`, and appends one record per true fruit. Returns the
// instances that matched none (false fruits).
int ScoreFruitInstances(const sim::RgbdFrame& frame,
                        const std::vector<perception::FruitInstance>& found,
                        const std::vector<TrueFruit>& truth, double radius_offset,
                        std::vector<FruitRecord>* out);

// The errors of the located fruits whose true distance from the RGB-D camera is in [lo, hi), m.
std::vector<double> LocatedErrors(const std::vector<FruitRecord>& fruits, double lo, double hi);

// The fruit localisation's metrics (summary.json's fruit_localisation and the check's cell
// overall): fruit_located_rate (of all fruits), fruit_located_rate_visible (of those at least
// half visible), fruit_false_per_cluster, fruit_err_m_{mean,median,p90,max}.
std::vector<std::pair<std::string, double>> FruitMetrics(const FruitLocalisation& fruits);

// The fault-tolerant cut of a 3D picking point `p` (PickingScoringConfig::second_cut_stroke):
// 1 when the jaws, r1 around p, reach the main stem (the polyline from the branch to the topmost
// fork), 2 when the second cut's shear from p towards `p_true` over the stroke passes within r1
// of it, 0 otherwise.
int FaultTolerantCut(const Eigen::Vector3d& p, const Eigen::Vector3d& p_true,
                     const std::vector<Eigen::Vector3d>& main_stem,
                     const PickingScoringConfig& scoring);

// The per-method metrics of summary.json, in its order: found_rate, stereo_matched_rate,
// success_r1, success_r2, picked_first_cut, picked_two_cuts (FaultTolerantCut),
// err_px_{mean,median,p90,max}, err_m_{mean,median,p90,max,std}, rel_err_mean, rel_err_max (err_m /
// true_range_m), rgbd_found_rate, rgbd_err_m_{mean,median,p90,max}, type_accuracy (NaN unless the
// method classifies; statistics over no samples are 0 here; quantiles are linear between order
// statistics, numpy's default).
std::vector<std::pair<std::string, double>> PickingMethodMetrics(
    const std::vector<const PickingRecord*>& records);

// The records by method name, methods in the order they first appear.
std::vector<std::pair<std::string, std::vector<const PickingRecord*>>> ByMethod(
    const std::vector<PickingRecord>& records);

// Over the clusters (the first method's rows): how many, the fraction that settled, the
// fraction of type B scenes.
struct PickingOverall {
  int clusters = 0;
  double settled = 0.0;
  double type_b_fraction = 0.0;
};
PickingOverall SummariseClusters(const std::vector<PickingRecord>& records);

}  // namespace silbench::bench
