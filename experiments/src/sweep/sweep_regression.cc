// The sweep report's T(d, v) regression (regression.json): the delay model fitted per cell (as
// the paper fits its Table 5), per target and to the reference table, and per group of cells
// when other grid keys than diameter and speed are swept.
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "silbench/experiments/report/regression.h"
#include "sweep_report_internal.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

json FitJson(const std::vector<DelaySample>& samples, QuadraticFit* fit_out, bool* ok) {
  json j;
  j["samples"] = samples.size();
  const QuadraticFit fit = FitQuadraticDelay(samples);
  if (ok) *ok = fit.fitted;
  j["fitted"] = fit.fitted;
  if (!fit.fitted) {
    j["reason"] = fit.reason;
    return j;
  }
  j["b"] = {fit.b[0], fit.b[1], fit.b[2], fit.b[3], fit.b[4], fit.b[5]};
  j["r2"] = fit.r2;
  j["pearson_d_t"] = fit.pearson_d;
  j["pearson_v_t"] = fit.pearson_v;
  if (fit_out) *fit_out = fit;
  return j;
}

// The labels of the grid keys other than diameter and speed, in grid order ("kind = onnx"):
// the T(d, v) fit is made for each too (one detector each, say). Empty without such keys.
std::vector<std::string> FitGroups(const Experiment& e, const std::vector<CellData>& cells) {
  std::vector<std::string> groups;
  for (const CellData& c : cells) {
    const std::string g = OtherKeysLabel(e, *c.cell, {kDiameterKey, kSpeedKey});
    if (!g.empty() && std::find(groups.begin(), groups.end(), g) == groups.end()) {
      groups.push_back(g);
    }
  }
  return groups;
}

}  // namespace

DelaySamples Samples(const Experiment& e, const std::vector<CellData>& cells,
                     const std::string* group) {
  DelaySamples d;
  for (const CellData& c : cells) {
    if (group && OtherKeysLabel(e, *c.cell, {kDiameterKey, kSpeedKey}) != *group) continue;
    const json& s = c.j.at("summary");
    if (s.at("measured").get<int>() > 0) {
      d.per_cell.push_back({c.d_m, c.v_mps, s.at("t_mean_s").get<double>()});
    }
    for (const json& t : c.j.at("targets")) {
      if (t.at("measured").get<bool>()) {
        d.per_target.push_back(
            {t.at("d_m").get<double>(), t.at("v_mps").get<double>(), t.at("t_s").get<double>()});
      }
    }
  }
  for (const ReferenceRow& r : e.reference)
    d.paper.push_back({r.d_cm / 100.0, r.v_mps, r.t_ms / 1000.0});
  return d;
}

json Regression(const Experiment& e, const std::vector<CellData>& cells, const DelaySamples& d,
                QuadraticFit* cell_fit, bool* cell_fitted) {
  json reg;
  reg["model"] = "T = b0 + b1 d + b2 v + b3 d v + b4 d^2 + b5 v^2 (paper 004 section 3.3)";
  reg["units"] = {{"d", "m"}, {"v", "m/s"}, {"T", "s"}};
  reg["primary"] = "per_cell";
  json jc = FitJson(d.per_cell, cell_fit, cell_fitted);
  jc["over"] =
      "one sample per cell: the cell's tube diameter, belt speed and mean T of its "
      "measured targets (as the paper fits its Table 5)";
  reg["per_cell"] = jc;
  json jt = FitJson(d.per_target, nullptr, nullptr);
  jt["over"] =
      "one sample per measured target: its diameter, the encoder speed at its laser "
      "edge, its T";
  reg["per_target"] = jt;
  if (!d.paper.empty()) {
    json jp = FitJson(d.paper, nullptr, nullptr);
    jp["over"] = "the reference table (" + fs::path(e.reference_path).filename().string() + ")";
    reg["reference"] = jp;
  }
  const std::vector<std::string> groups = FitGroups(e, cells);
  if (!groups.empty()) {
    json by = json::array();
    for (const std::string& g : groups) {
      const DelaySamples s = Samples(e, cells, &g);
      by.push_back({{"group", g},
                    {"per_cell", FitJson(s.per_cell, nullptr, nullptr)},
                    {"per_target", FitJson(s.per_target, nullptr, nullptr)}});
    }
    reg["groups"] = by;
  }
  return reg;
}

}  // namespace silbench::experiments
