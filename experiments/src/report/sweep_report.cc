// The sweep's results, regression, plots, report and manifest, built from the cell files alone.
#include "silbench/experiments/report/sweep_report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "error_budget.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/experiments/report/regression.h"
#include "silbench/experiments/sweep/sweep.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/sim/physics_engine.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr const char* kDiameterKey = "targets.tube.diameter";
constexpr const char* kSpeedKey = "belt.speed";

struct CellData {
  const ExperimentCell* cell = nullptr;
  json j;
  double d_m = 0.0, v_mps = 0.0;
  const ReferenceRow* paper = nullptr;
};

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Html(const std::string& s) { return io::XmlEscape(s); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

void WritePngAtomic(const std::string& path, const ImageRgb8& image) {
  const fs::path p(path);
  const std::string tmp =
      (p.parent_path() / ("." + p.filename().string() + ".tmp-" + io::TempSuffix())).string();
  io::WritePngRgb8(tmp, image);
  io::FsyncFile(tmp);
  fs::rename(tmp, path);
  io::FsyncDir(p.parent_path().string());
}

std::vector<CellData> LoadCells(const Experiment& e, const fs::path& out, bool quick) {
  std::vector<CellData> cells;
  for (const ExperimentCell& cell : e.cells) {
    const fs::path file = out / "cells" / cell.slug / "cell.json";
    CellData c;
    c.cell = &cell;
    try {
      c.j = json::parse(io::ReadFile(file.string()));
    } catch (const json::exception& ex) {
      throw std::runtime_error(file.string() + ": not valid JSON: " + ex.what());
    }
    if (c.j.value("key", std::string()) != cell.key || c.j.value("quick", !quick) != quick) {
      throw std::runtime_error(file.string() + ": holds another cell (key or --quick differs)");
    }
    c.d_m = c.j.at("d_m").get<double>();
    c.v_mps = c.j.at("v_mps").get<double>();
    for (const ReferenceRow& row : e.reference) {
      if (std::abs(row.d_cm - 100.0 * c.d_m) < 1e-6 && std::abs(row.v_mps - c.v_mps) < 1e-9) {
        c.paper = &row;
      }
    }
    cells.push_back(std::move(c));
  }
  return cells;
}

std::string ResultsCsv(const Experiment& e, const std::vector<CellData>& cells) {
  std::ostringstream o;
  o << "cell";
  for (const std::string& k : e.grid_keys) o << ',' << CsvField(k);
  o << ",repeat,d_m,v_mps,triggered,total,ptrig,err_mean_m,err_std_m,t_mean_s,t_std_s,"
       "centre_offset_mean_m,centre_offset_std_m,measured,calibration_latency_s,false_triggers,"
       "id_switches,frames,frames_dropped,seed";
  for (const auto& [name, value] : TrackingSummaryValues({})) o << ',' << name;
  o << '\n';
  for (const CellData& c : cells) {
    const json& s = c.j.at("summary");
    o << c.cell->index;
    for (const ExperimentParam& p : c.cell->params) o << ',' << CsvField(p.value);
    o << ',' << c.cell->repeat << ',' << F("%.6g", c.d_m) << ',' << F("%.6g", c.v_mps) << ','
      << s.at("triggered").get<int>() << ',' << s.at("total").get<int>() << ','
      << F("%.6f", s.at("ptrig").get<double>()) << ','
      << F("%.7f", s.at("err_mean_m").get<double>()) << ','
      << F("%.7f", s.at("err_std_m").get<double>()) << ','
      << F("%.7f", s.at("t_mean_s").get<double>()) << ','
      << F("%.7f", s.at("t_std_s").get<double>()) << ','
      << F("%.7f", s.at("centre_offset_mean_m").get<double>()) << ','
      << F("%.7f", s.at("centre_offset_std_m").get<double>()) << ',' << s.at("measured").get<int>()
      << ',' << F("%.7f", s.at("calibration_latency_s").get<double>()) << ','
      << s.at("false_triggers").get<int>() << ',' << s.at("id_switches").get<int>() << ','
      << s.at("frames").get<long long>() << ',' << s.at("frames_dropped").get<long long>() << ','
      << c.j.at("seed").get<std::uint64_t>();
    for (const auto& [k, unused] : TrackingSummaryValues({})) {
      o << ',';  // empty for a cell recorded before tracking metrics existed
      if (s.contains(k)) o << F("%.6f", s.at(k).get<double>());
    }
    o << '\n';
  }
  return o.str();
}

json FitJson(const std::vector<DelaySample>& samples, QuadraticFit* fit_out, bool* ok) {
  json j;
  j["samples"] = samples.size();
  try {
    const QuadraticFit fit = FitQuadraticDelay(samples);
    j["fitted"] = true;
    j["b"] = {fit.b[0], fit.b[1], fit.b[2], fit.b[3], fit.b[4], fit.b[5]};
    j["r2"] = fit.r2;
    j["pearson_d_t"] = fit.pearson_d;
    j["pearson_v_t"] = fit.pearson_v;
    if (fit_out) *fit_out = fit;
    if (ok) *ok = true;
  } catch (const std::invalid_argument& ex) {
    j["fitted"] = false;
    j["reason"] = ex.what();
    if (ok) *ok = false;
  }
  return j;
}

// Groups for the line charts: x from the swept speed (or the first grid key), one series per
// diameter (or per value of another grid key). Repeats are averaged.
struct ChartData {
  std::string x_key, series_key;
  bool x_numeric = true;
  std::vector<std::string> x_values;       // in grid order, unique
  std::vector<std::string> series_values;  // in grid order, unique (one "" without a series key)
  std::vector<std::string> series_main;    // each series' value of series_key
  std::vector<std::string> series_extra;   // and of the other grid keys ("onnx")
  // (series index, x index) -> cells
  std::map<std::pair<int, int>, std::vector<const CellData*>> at;
};

std::string ParamValue(const ExperimentCell& c, const std::string& key) {
  for (const ExperimentParam& p : c.params)
    if (p.key == key) return p.value;
  return "";
}

// "kind = onnx, ..." (or "onnx, ..." without the keys): the cell's values of the grid keys not
// in `shown` (keys by their last part), in grid order; "" when there are none.
std::string OtherKeysLabel(const Experiment& e, const ExperimentCell& c,
                           const std::vector<std::string>& shown, bool with_keys = true) {
  std::string label;
  for (const std::string& k : e.grid_keys) {
    if (std::find(shown.begin(), shown.end(), k) != shown.end()) continue;
    const std::size_t dot = k.rfind('.');
    const std::string name = dot == std::string::npos ? k : k.substr(dot + 1);
    label += (label.empty() ? "" : ", ") + (with_keys ? name + " = " : "") + ParamValue(c, k);
  }
  return label;
}

bool Numeric(const std::string& s, double* v) {
  try {
    std::size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

ChartData Group(const Experiment& e, const std::vector<CellData>& cells) {
  ChartData g;
  const auto& keys = e.grid_keys;
  auto has = [&](const char* k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  g.x_key = has(kSpeedKey) ? kSpeedKey : keys.front();
  if (has(kDiameterKey) && g.x_key != kDiameterKey) {
    g.series_key = kDiameterKey;
  } else {
    for (const std::string& k : keys) {
      if (k != g.x_key) {
        g.series_key = k;
        break;
      }
    }
  }
  for (const CellData& c : cells) {
    const std::string x = ParamValue(*c.cell, g.x_key);
    const std::string main = g.series_key.empty() ? "" : ParamValue(*c.cell, g.series_key);
    const std::string extra = OtherKeysLabel(e, *c.cell, {g.x_key, g.series_key}, false);
    const std::string s = main + '\x1f' + extra;
    auto xi = std::find(g.x_values.begin(), g.x_values.end(), x);
    if (xi == g.x_values.end()) xi = g.x_values.insert(g.x_values.end(), x);
    auto si = std::find(g.series_values.begin(), g.series_values.end(), s);
    if (si == g.series_values.end()) {
      si = g.series_values.insert(g.series_values.end(), s);
      g.series_main.push_back(main);
      g.series_extra.push_back(extra);
    }
    g.at[{static_cast<int>(si - g.series_values.begin()),
          static_cast<int>(xi - g.x_values.begin())}]
        .push_back(&c);
    double v = 0.0;
    g.x_numeric &= Numeric(x, &v);
  }
  return g;
}

double XOf(const ChartData& g, int xi) {
  double v = 0.0;
  return g.x_numeric && Numeric(g.x_values[static_cast<std::size_t>(xi)], &v) ? v : xi;
}

std::string SeriesLabel(const ChartData& g, const std::string& value) {
  if (g.series_key.empty()) return "simulated";
  double v = 0.0;
  if (g.series_key == kDiameterKey && Numeric(value, &v))
    return "d = " + F("%g", 100.0 * v) + " cm";
  return g.series_key + " = " + value;
}

std::string SeriesLabel(const ChartData& g, std::size_t si) {
  const std::string main = SeriesLabel(g, g.series_main[si]);
  return g.series_extra[si].empty() ? main : main + ", " + g.series_extra[si];
}

std::string AxisLabel(const std::string& key) {
  if (key == kSpeedKey) return "belt speed v (m/s)";
  if (key == kDiameterKey) return "tube diameter d (m)";
  return key;
}

// One line chart of a per-cell value (`metric` maps a cell to the plotted number), with the
// reference table's values as dashed series when the grid is diameter x speed.
ImageRgb8 MetricChart(const Experiment& e, const ChartData& g, const std::string& title,
                      const std::string& y_label,
                      const std::function<double(const CellData&)>& metric,
                      const std::function<double(const ReferenceRow&)>& paper_metric,
                      double y_max) {
  LineChart chart;
  chart.title = title;
  chart.x_label = AxisLabel(g.x_key) + (g.x_numeric ? "" : " (index)");
  chart.y_label = y_label;
  if (y_max > 0.0) chart.y_max = y_max;
  for (std::size_t si = 0; si < g.series_values.size(); ++si) {
    PlotSeries s;
    s.label = SeriesLabel(g, si);
    s.color = SeriesColor(static_cast<int>(si));
    for (std::size_t xi = 0; xi < g.x_values.size(); ++xi) {
      auto it = g.at.find({static_cast<int>(si), static_cast<int>(xi)});
      if (it == g.at.end()) continue;
      double sum = 0.0;
      for (const CellData* c : it->second) sum += metric(*c);
      s.x.push_back(XOf(g, static_cast<int>(xi)));
      s.y.push_back(sum / static_cast<double>(it->second.size()));
    }
    chart.series.push_back(s);
  }
  if (g.x_numeric) {
    for (std::size_t xi = 0; xi < g.x_values.size(); ++xi)
      chart.x_ticks.push_back(XOf(g, static_cast<int>(xi)));
    std::sort(chart.x_ticks.begin(), chart.x_ticks.end());
  }
  // The paper's values, for the same diameters, against speed (coloured as the first series of
  // each diameter).
  if (!e.reference.empty() && g.x_key == kSpeedKey) {
    for (std::size_t si = 0; si < g.series_values.size(); ++si) {
      double d = 0.0;
      if (g.series_key != kDiameterKey || !Numeric(g.series_main[si], &d)) continue;
      if (std::find(g.series_main.begin(), g.series_main.begin() + static_cast<long>(si),
                    g.series_main[si]) != g.series_main.begin() + static_cast<long>(si)) {
        continue;
      }
      PlotSeries s;
      s.label = "paper, " + SeriesLabel(g, g.series_main[si]);
      s.color = SeriesColor(static_cast<int>(si));
      s.dashed = true;
      std::vector<const ReferenceRow*> rows;
      for (const ReferenceRow& r : e.reference)
        if (std::abs(r.d_cm - 100.0 * d) < 1e-6) rows.push_back(&r);
      std::sort(rows.begin(), rows.end(),
                [](const ReferenceRow* a, const ReferenceRow* b) { return a->v_mps < b->v_mps; });
      for (const ReferenceRow* r : rows) {
        s.x.push_back(r->v_mps);
        s.y.push_back(paper_metric(*r));
      }
      if (s.x.empty()) continue;
      chart.series.push_back(s);
      for (double x : s.x) {
        if (std::none_of(chart.x_ticks.begin(), chart.x_ticks.end(),
                         [x](double t) { return std::abs(t - x) < 1e-9; })) {
          chart.x_ticks.push_back(x);
        }
      }
      std::sort(chart.x_ticks.begin(), chart.x_ticks.end());
    }
  }
  return DrawLineChart(chart);
}

std::string Ratio(double sim, double paper) {
  if (!(std::abs(paper) > 0.0)) return "&mdash;";
  return F("%.2f", sim / paper);
}

std::string FitRow(const std::string& name, const json& fit, const std::string& what) {
  std::ostringstream o;
  o << "<tr><td>" << name << "</td><td>" << what << "</td>";
  if (!fit.value("fitted", false)) {
    o << "<td colspan=\"9\">not fitted: " << Html(fit.value("reason", std::string("?")))
      << "</td></tr>\n";
    return o.str();
  }
  o << "<td>" << fit.at("samples").get<std::size_t>() << "</td>";
  for (int i = 0; i < 6; ++i)
    o << "<td>" << F("%.4g", fit.at("b")[static_cast<std::size_t>(i)].get<double>()) << "</td>";
  o << "<td>" << F("%.3f", fit.at("r2").get<double>()) << "</td><td>"
    << F("%.3f", fit.at("pearson_d_t").get<double>()) << " / "
    << F("%.3f", fit.at("pearson_v_t").get<double>()) << "</td></tr>\n";
  return o.str();
}

// The T(d, v) fit inputs: one sample per cell (its mean T), per measured target, per row of
// the paper's table.
struct DelaySamples {
  std::vector<DelaySample> per_cell, per_target, paper;
};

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

// The samples of the cells of `group` (all cells when null).
DelaySamples Samples(const Experiment& e, const std::vector<CellData>& cells,
                     const std::string* group = nullptr) {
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

// regression.json: per cell (as the paper: one mean T per cell), per target, the paper's.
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

using PlotList = std::vector<std::pair<std::string, std::string>>;  // file, caption

// The fitted T(d, v) over the cells' range (the paper's Fig. 12).
ContourChart DelayContour(const QuadraticFit& cell_fit, const std::vector<DelaySample>& per_cell) {
  ContourChart cc;
  cc.title = "Fitted T(d, v), per-cell regression (R^2 = " + F("%.3f", cell_fit.r2) + ")";
  cc.x_label = "tube diameter d (cm)";
  cc.y_label = "belt speed v (m/s)";
  cc.z_label = "T (ms)";
  double d0 = 1e9, d1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (const DelaySample& s : per_cell) {
    d0 = std::min(d0, s.d);
    d1 = std::max(d1, s.d);
    v0 = std::min(v0, s.v);
    v1 = std::max(v1, s.v);
  }
  // A margin around the cells so that their marks stay inside the plot.
  cc.x0 = 100.0 * (d0 - 0.06 * (d1 - d0));
  cc.x1 = 100.0 * (d1 + 0.06 * (d1 - d0));
  cc.y0 = v0 - 0.06 * (v1 - v0);
  cc.y1 = v1 + 0.06 * (v1 - v0);
  cc.f = [cell_fit](double d_cm, double v) { return 1000.0 * cell_fit.Predict(d_cm / 100.0, v); };
  for (const DelaySample& s : per_cell) {
    cc.points.push_back({100.0 * s.d, s.v, F("%.1f", 1000.0 * s.t)});
  }
  return cc;
}

PlotList WritePlots(const Experiment& e, const std::vector<CellData>& cells, const fs::path& out,
                    const QuadraticFit& cell_fit, bool cell_fitted,
                    const std::vector<DelaySample>& per_cell) {
  const ChartData g = Group(e, cells);
  auto summary = [](const char* k) {
    return [k](const CellData& c) { return c.j.at("summary").at(k).get<double>(); };
  };
  const auto ptrig = summary("ptrig");
  const auto err = summary("err_mean_m");
  const auto tmean = summary("t_mean_s");
  PlotList plots;
  WritePngAtomic((out / "plots/ptrig_vs_v.png").string(),
                 MetricChart(
                     e, g, "Triggering accuracy Ptrig", "Ptrig (%)",
                     [&](const CellData& c) { return 100.0 * ptrig(c); },
                     [](const ReferenceRow& r) { return r.ptrig_pct; }, 105.0));
  plots.emplace_back("plots/ptrig_vs_v.png", "Ptrig per cell (dashed: the paper's Table 5).");
  WritePngAtomic((out / "plots/err_vs_v.png").string(),
                 MetricChart(
                     e, g, "Dynamic localization error Err", "mean Err (cm)",
                     [&](const CellData& c) { return 100.0 * err(c); },
                     [](const ReferenceRow& r) { return r.err_cm; }, 0.0));
  plots.emplace_back("plots/err_vs_v.png", "Mean Err = |L1 - L2| / 2 per cell.");
  WritePngAtomic((out / "plots/t_vs_v.png").string(),
                 MetricChart(
                     e, g, "Err duration T = Err / v", "mean T (ms)",
                     [&](const CellData& c) { return 1000.0 * tmean(c); },
                     [](const ReferenceRow& r) { return r.t_ms; }, 0.0));
  plots.emplace_back("plots/t_vs_v.png", "Mean T per cell.");
  if (cell_fitted) {
    const ContourChart cc = DelayContour(cell_fit, per_cell);
    WritePngAtomic((out / "plots/t_contour.png").string(), DrawContourChart(cc));
    plots.emplace_back("plots/t_contour.png",
                       "The fitted delay model T(d, v) (in the manner of the paper's Fig. 12); "
                       "dots: the cells' measured mean T in ms.");
  }
  const CellData& trace_cell = cells[cells.size() / 2];
  {
    const std::string bytes =
        io::ReadFile((out / "cells" / trace_cell.cell->slug / "trace.png").string());
    io::WriteFileAtomic((out / "plots/trace.png").string(), bytes);
    plots.emplace_back("plots/trace.png",
                       "Oscilloscope trace of cell " + trace_cell.cell->key +
                           ": laser (ground truth, L1) and PTA (vision, L2) signals.");
  }

  return plots;
}

// The results table, one row per cell, the paper's values beside them.
std::string ResultsTableHtml(const Experiment& e, const std::vector<CellData>& cells) {
  std::ostringstream h;
  h << "<h2>Results</h2>\n<table><tr><th>cell</th>";
  for (const std::string& k : e.grid_keys) h << "<th class=\"l\">" << Html(k) << "</th>";
  if (e.repeats > 1) h << "<th>repeat</th>";
  const bool with_paper = !e.reference.empty();
  h << "<th>triggered / total</th><th>Ptrig (%)</th>";
  if (with_paper) h << "<th class=\"paper\">paper</th><th>ratio</th>";
  h << "<th>Err (cm)</th>";
  if (with_paper) h << "<th class=\"paper\">paper</th><th>ratio</th>";
  h << "<th>T (ms)</th>";
  if (with_paper) h << "<th class=\"paper\">paper</th><th>ratio</th>";
  h << "<th>false triggers</th><th>id switches</th><th>frames (dropped)</th><th>trace</th></tr>\n";
  for (const CellData& c : cells) {
    const json& s = c.j.at("summary");
    const double p = 100.0 * s.at("ptrig").get<double>();
    const double er = 100.0 * s.at("err_mean_m").get<double>();
    const double t = 1000.0 * s.at("t_mean_s").get<double>();
    h << "<tr><td>" << c.cell->index << "</td>";
    for (const ExperimentParam& pr : c.cell->params)
      h << "<td class=\"l\">" << Html(pr.value) << "</td>";
    if (e.repeats > 1) h << "<td>" << c.cell->repeat << "</td>";
    h << "<td>" << s.at("triggered").get<int>() << " / " << s.at("total").get<int>() << "</td><td>"
      << F("%.1f", p) << "</td>";
    auto paper_cols = [&](double sim, double ref, const char* fmt) {
      if (!with_paper) return;
      if (c.paper) {
        h << "<td class=\"paper\">" << F(fmt, ref) << "</td><td>" << Ratio(sim, ref) << "</td>";
      } else {
        h << "<td class=\"paper\">&mdash;</td><td>&mdash;</td>";
      }
    };
    paper_cols(p, c.paper ? c.paper->ptrig_pct : 0.0, "%.0f");
    h << "<td>" << F("%.2f", er) << "</td>";
    paper_cols(er, c.paper ? c.paper->err_cm : 0.0, "%.2f");
    h << "<td>" << F("%.1f", t) << "</td>";
    paper_cols(t, c.paper ? c.paper->t_ms : 0.0, "%.0f");
    h << "<td>" << s.at("false_triggers").get<int>() << "</td><td>"
      << s.at("id_switches").get<int>() << "</td><td>" << s.at("frames").get<long long>() << " ("
      << s.at("frames_dropped").get<long long>() << ")</td><td><a href=\"cells/"
      << Html(c.cell->slug) << "/trace.png\">png</a></td></tr>\n";
  }
  h << "</table>\n";
  if (with_paper) {
    h << "<p class=\"paper\">Paper columns: "
      << Html(fs::path(e.reference_path).filename().string())
      << " (Table 5 of the trunk-seek paper, the physical bench with its YOLOv8n detector); "
         "ratio = simulated / paper.</p>\n";
  }
  h << "<p>Err = |L1 - L2| / 2 with L1 the laser (ground-truth) length and L2 the PTA (vision) "
       "length, both v times the pulse duration; T = Err / v. Per-cell files: "
       "<code>cells/&lt;cell&gt;/cell.json</code>, <code>targets.csv</code>. All rows: "
       "<a href=\"results.csv\">results.csv</a>.</p>\n";

  return h.str();
}

std::vector<BudgetCell> BudgetCells(const std::vector<CellData>& cells) {
  std::vector<BudgetCell> out;
  for (const CellData& c : cells) {
    const json& s = c.j.at("summary");
    out.push_back({ParamValue(*c.cell, kVariantKey), c.d_m, c.v_mps, s.at("ptrig").get<double>(),
                   s.at("err_mean_m").get<double>(), s.at("t_mean_s").get<double>()});
  }
  return out;
}

std::string ReportHtml(const Experiment& e, const std::vector<CellData>& cells, bool quick,
                       const json& reg, const PlotList& plots) {
  const std::string renderer = cells.front().j.value("renderer", std::string("?"));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>SILBench sweep: "
    << Html(e.name)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px "
       "7px;text-align:right}th{background:#f2f2f2}td.l,th.l{text-align:left}"
       "pre{background:#f7f7f7;padding:1em;overflow:auto}img{max-width:100%}"
       ".paper{color:#555}</style></head><body>\n";
  h << "<h1>SILBench sweep: " << Html(e.name) << "</h1>\n";
  if (!e.description.empty()) h << "<p>" << Html(e.description) << "</p>\n";
  h << "<p>" << cells.size() << " cells, " << (quick ? e.quick_targets : e.targets)
    << " targets per cell"
    << (quick ? " (<b>--quick</b>: a first look; run without --quick "
                "for the full size)"
              : "")
    << ", experiment seed " << e.seed << ". Reproduce with <code>silbench sweep " << Html(e.path)
    << " --out DIR" << (quick ? " --quick" : "") << "</code>.</p>\n";

  h << ResultsTableHtml(e, cells);
  if (!e.variants.empty()) h << ErrorBudgetHtml(e, BudgetCells(cells));
  h << "<h2>Delay model T(d, v)</h2>\n<p>T = b0 + b1 d + b2 v + b3 d v + b4 d&sup2; + b5 v&sup2; "
       "by least squares, d in m, v in m/s, T in s (<a href=\"regression.json\">"
       "regression.json</a>). The per-cell fit is the paper's (one mean T per cell).</p>\n"
       "<table><tr><th class=\"l\">fit</th><th class=\"l\">over</th><th>n</th><th>b0</th>"
       "<th>b1</th><th>b2</th><th>b3</th><th>b4</th><th>b5</th><th>R&sup2;</th>"
       "<th>Pearson d,T / v,T</th></tr>\n";
  h << FitRow("simulated, per cell", reg["per_cell"], "cells");
  h << FitRow("simulated, per target", reg["per_target"], "targets");
  if (reg.contains("groups")) {
    for (const json& g : reg["groups"]) {
      const std::string name = g.at("group").get<std::string>();
      h << FitRow("simulated, per cell, " + Html(name), g.at("per_cell"), "cells");
      h << FitRow("simulated, per target, " + Html(name), g.at("per_target"), "targets");
    }
  }
  if (reg.contains("reference")) h << FitRow("paper", reg["reference"], "Table 5 cells");
  h << "</table>\n<h2>Plots</h2>\n";
  for (const auto& [file, caption] : plots) {
    h << "<figure><img src=\"" << file << "\" alt=\"" << Html(caption) << "\"><figcaption>"
      << Html(caption) << "</figcaption></figure>\n";
  }
  h << "<h2>Provenance</h2>\n<table>"
    << "<tr><td class=\"l\">silbench</td><td class=\"l\">" << Html(SilbenchVersion())
    << "</td></tr><tr><td class=\"l\">git commit</td><td class=\"l\">" << Html(BuildGitCommit())
    << "</td></tr><tr><td class=\"l\">physics</td><td class=\"l\">"
    << Html(sim::PhysicsEngineVersion()) << "</td></tr><tr><td class=\"l\">renderer</td><td "
    << "class=\"l\">" << Html(renderer) << "</td></tr><tr><td class=\"l\">perception</td><td "
    << "class=\"l\">" << Html(OpenCvVersion())
    << "</td></tr><tr><td class=\"l\">experiment seed</td><td class=\"l\">" << e.seed
    << " (cell seeds in results.csv)</td></tr><tr><td class=\"l\">scene</td><td class=\"l\">"
    << Html(e.scene_path) << "</td></tr></table>\n";
  h << "<h3>Experiment file (<a href=\"experiment.yaml\">experiment.yaml</a>)</h3>\n<pre>"
    << Html(e.text) << "</pre>\n";
  h << "<p>Every output with its SHA-256: <a href=\"MANIFEST.sha256\">MANIFEST.sha256</a> "
       "(check with <code>sha256sum -c MANIFEST.sha256</code>).</p>\n</body></html>\n";

  return h.str();
}

// MANIFEST.sha256, in sha256sum's format, of every result file: not itself, not the temporary
// files (names starting with '.') and not slurm/ (the job scripts and logs of `--slurm`, which
// differ from one submission to the next while the results do not).
void WriteManifest(const fs::path& out) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), out).generic_string();
    if (rel == "MANIFEST.sha256" || rel[0] == '.' || rel.find("/.") != std::string::npos ||
        rel.rfind("slurm/", 0) == 0) {
      continue;
    }
    files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  std::ostringstream m;
  for (const std::string& f : files)
    m << io::Sha256Hex(io::ReadFile((out / f).string())) << "  " << f << '\n';
  io::WriteFileAtomic((out / "MANIFEST.sha256").string(), m.str());
}

}  // namespace

void WriteSweepReport(const Experiment& e, const std::string& out_dir, bool quick) {
  const fs::path out(out_dir);
  const std::vector<CellData> cells = LoadCells(e, out, quick);
  fs::create_directories(out / "plots");
  io::WriteFileAtomic((out / "results.csv").string(), ResultsCsv(e, cells));
  if (!e.variants.empty()) {
    io::WriteFileAtomic((out / "error_budget.csv").string(), ErrorBudgetCsv(e, BudgetCells(cells)));
  }
  const DelaySamples samples = Samples(e, cells);
  QuadraticFit cell_fit;
  bool cell_fitted = false;
  const json reg = Regression(e, cells, samples, &cell_fit, &cell_fitted);
  io::WriteFileAtomic((out / "regression.json").string(), reg.dump(2) + "\n");
  const PlotList plots = WritePlots(e, cells, out, cell_fit, cell_fitted, samples.per_cell);
  io::WriteFileAtomic((out / "experiment.yaml").string(), e.text);
  io::WriteFileAtomic((out / "report.html").string(), ReportHtml(e, cells, quick, reg, plots));
  WriteManifest(out);
}

}  // namespace silbench::experiments
