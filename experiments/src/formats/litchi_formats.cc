#include "silbench/experiments/formats/litchi_formats.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/core/statistics.h"

namespace silbench::experiments {

std::string PickingCsv(const std::vector<bench::PickingRecord>& rows) {
  std::ostringstream o;
  o << "cluster,seed,fruits,settled,settle_time_s,type,deviation_deg,method,found,failure,pred_u,"
       "pred_v,true_u,true_v,err_px,stereo_matched,pred_x,pred_y,pred_z,true_x,true_y,true_z,"
       "err_m,within_r1,within_r2,cut,rgbd_found,rgbd_err_m,rgbd_depth_source,pred_type\n";
  char buf[1024];
  for (const bench::PickingRecord& r : rows) {
    std::snprintf(buf, sizeof(buf),
                  "%d,%llu,%d,%d,%.3f,%c,%.2f,%s,%d,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%.5f,%.5f,%.5f,"
                  "%.5f,%.5f,%.5f,%.5f,%d,%d,%d,%d,%.5f,%s,%s\n",
                  r.cluster, static_cast<unsigned long long>(r.seed), r.fruits, r.settled,
                  r.settle_time_s, r.type, r.deviation_deg, perception::PickingMethodName(r.method),
                  r.found, r.failure.empty() ? "" : ("\"" + r.failure + "\"").c_str(), r.pred_u,
                  r.pred_v, r.true_u, r.true_v, r.err_px, r.stereo_matched, r.pred_x, r.pred_y,
                  r.pred_z, r.true_x, r.true_y, r.true_z, r.err_m, r.within_r1, r.within_r2, r.cut,
                  r.rgbd_found, r.rgbd_err_m, perception::DepthSourceName(r.rgbd_depth_source),
                  r.pred_type ? std::string(1, r.pred_type).c_str() : "");
    o << buf;
  }
  return o.str();
}

std::string FruitCsv(const std::vector<bench::FruitRecord>& rows) {
  const bool views = std::any_of(rows.begin(), rows.end(),
                                 [](const bench::FruitRecord& r) { return r.view >= 0; });
  std::ostringstream o;
  o << (views ? "view," : "")
    << "cluster,fruit,true_x,true_y,true_z,true_range_m,visible_fraction,located,pred_x,pred_y,"
       "pred_z,err_m\n";
  char buf[512];
  for (const bench::FruitRecord& r : rows) {
    if (views) o << r.view << ',';
    std::snprintf(buf, sizeof(buf), "%d,%d,%.5f,%.5f,%.5f,%.5f,%.4f,%d,%.5f,%.5f,%.5f,%.5f\n",
                  r.cluster, r.fruit, r.true_x, r.true_y, r.true_z, r.true_range_m,
                  r.visible_fraction, r.located, r.pred_x, r.pred_y, r.pred_z, r.err_m);
    o << buf;
  }
  return o.str();
}

std::string FruitLocalisationJson(const bench::FruitLocalisation& fruits) {
  nlohmann::ordered_json f = {{"fruits", fruits.fruits.size()},
                              {"false_fruits", fruits.false_fruits}};
  for (const auto& [k, v] : bench::FruitMetrics(fruits)) f[k] = v;
  // By the true distance from the RGB-D camera, in 0.5 m bins (those with fruits).
  nlohmann::ordered_json bins = nlohmann::ordered_json::array();
  for (int b = 0; b < 40; ++b) {
    const double lo = 0.5 * b, hi = lo + 0.5;
    int total = 0;
    for (const bench::FruitRecord& r : fruits.fruits)
      total += r.true_range_m >= lo && r.true_range_m < hi;
    if (total == 0) continue;
    const std::vector<double> e = bench::LocatedErrors(fruits.fruits, lo, hi);
    bins.push_back({{"range_m", {lo, hi}},
                    {"fruits", total},
                    {"located", e.size()},
                    {"err_m_mean", Mean(e)},
                    {"err_m_median", Quantile(e, 0.5)},
                    {"err_m_max", Max(e)}});
  }
  f["by_distance"] = bins;
  return f.dump();
}

std::string PickingSummaryJson(const bench::LitchiBenchConfig& config,
                               const std::vector<bench::PickingRecord>& records,
                               const perception::StereoCalibration* calibration,
                               const bench::FruitLocalisation* fruits) {
  nlohmann::ordered_json j;
  j["scene"] = config.source_file;
  j["seed"] = config.seed;
  j["r1_m"] = config.scoring.r1;
  j["r2_m"] = config.scoring.r2;
  const bench::PickingOverall overall = bench::SummariseClusters(records);
  j["clusters"] = overall.clusters;
  j["settled"] = overall.settled;
  j["type_b_fraction"] = overall.type_b_fraction;
  nlohmann::ordered_json cal = {
      {"source", perception::StereoCalibrationSourceName(config.picking.stereo_calibration)}};
  if (calibration) {
    cal["views"] = calibration->views;
    cal["views_used"] = calibration->views_used;
    cal["rms_px"] = calibration->rms_px;
    cal["left_rms_px"] = calibration->left_rms_px;
    cal["right_rms_px"] = calibration->right_rms_px;
    cal["baseline_m"] = calibration->baseline_m();
    cal["left_fx_px"] = calibration->left.fx;
  }
  j["stereo_calibration"] = cal;
  nlohmann::ordered_json methods = nlohmann::ordered_json::object();
  for (const auto& [name, rs] : bench::ByMethod(records)) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : bench::PickingMethodMetrics(rs)) m[k] = v;
    methods[name] = m;
  }
  j["methods"] = methods;
  if (fruits)
    j["fruit_localisation"] = nlohmann::ordered_json::parse(FruitLocalisationJson(*fruits));
  return j.dump(2) + "\n";
}

}  // namespace silbench::experiments
