// The sweep report's plots: Ptrig, Err and T per cell against the swept key (one line per
// diameter or other grid value, the paper's values dashed), the fitted T(d, v) as a contour
// chart, and the oscilloscope trace of one cell; each PNG written atomically.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silbench/core/parse.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/experiments/report/regression.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "sweep_report_internal.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

void WritePngAtomic(const std::string& path, const ImageRgb8& image) {
  const fs::path p(path);
  const std::string tmp =
      (p.parent_path() / ("." + p.filename().string() + ".tmp-" + io::TempSuffix())).string();
  io::WritePngRgb8(tmp, image);
  io::FsyncFile(tmp);
  fs::rename(tmp, path);
  io::FsyncDir(p.parent_path().string());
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

bool Numeric(const std::string& s, double* v) {
  const std::optional<double> parsed = ParseDouble(s);
  if (parsed) *v = *parsed;
  return parsed.has_value();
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

}  // namespace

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

}  // namespace silbench::experiments
