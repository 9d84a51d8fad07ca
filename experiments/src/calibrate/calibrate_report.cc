// The outputs of silbench calibrate: calibrated.yaml (a --set-file), fit.json, the per-cell,
// leave-one-cell-out, bootstrap and history tables, plots and report.html.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "calibrate/calibrate_internal.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/experiments/report/regression.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// The shortest decimal that reads back as exactly `v` (so the --set-file reproduces the fit).
std::string Shortest(double v) {
  for (int p = 1; p <= 17; ++p) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  return F("%.17g", v);
}

double ErrCm(const CellScore& s) { return s.measured > 0 ? 100.0 * s.err_m : NAN; }
double PtrigPct(const CellScore& s) { return 100.0 * s.ptrig; }
double TMs(const CellScore& s) { return s.measured > 0 ? 1000.0 * s.t_s : NAN; }

bool ErrWithin(const CellScore& s, const ReferenceRow& ref) {
  return std::isfinite(ErrCm(s)) && std::abs(ErrCm(s) - ref.err_cm) <= 0.3 * ref.err_cm;
}
bool PtrigWithin(const CellScore& s, const ReferenceRow& ref) {
  return std::abs(PtrigPct(s) - ref.ptrig_pct) <= 5.0 + 1e-9;
}

struct Stats {
  double mean = 0.0, std = 0.0, lo = 0.0, hi = 0.0;  // lo, hi: 2.5 and 97.5 percentiles
};

Stats StatsOf(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x / static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(pos);
    const double f = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  };
  s.lo = at(0.025);
  s.hi = at(0.975);
  return s;
}

// T(d, v) regressed over the cells (as the paper's Table 5), when there are enough of them.
json DelayFit(const std::vector<MatchedCell>& cells, const std::vector<CellScore>* scores) {
  std::vector<DelaySample> samples;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const double t = scores ? (*scores)[i].t_s : cells[i].ref.t_ms / 1000.0;
    if (scores && (*scores)[i].measured == 0) continue;
    samples.push_back({cells[i].ref.d_cm / 100.0, cells[i].ref.v_mps, t});
  }
  const QuadraticFit f = FitQuadraticDelay(samples);
  if (!f.fitted) return {{"reason", f.reason}};
  return {
      {"r2", f.r2}, {"pearson_d", f.pearson_d}, {"pearson_v", f.pearson_v}, {"cells", f.samples}};
}

json ScoreJson(const CellScore& s) {
  return {{"ptrig_pct", PtrigPct(s)},
          {"err_cm", std::isfinite(ErrCm(s)) ? json(ErrCm(s)) : json()},
          {"t_ms", std::isfinite(TMs(s)) ? json(TMs(s)) : json()},
          {"triggered", s.triggered},
          {"total", s.total},
          {"measured", s.measured}};
}

json FitJson(const Experiment& e, const CalibrateOptions& o, const CalibrationResults& r) {
  json j;
  j["experiment"] = e.name;
  j["mode"] = r.replayed ? "replay" : "simulate";
  j["targets_per_cell"] = o.quick ? e.quick_targets : e.targets;
  j["objective"] = r.fit.objective;
  j["objective_uncalibrated"] = r.objective_uncalibrated;
  j["evaluations"] = r.total_evaluations;
  j["evaluations_main_fit"] = r.fit.evaluations;
  json keys = json::array();
  for (std::size_t k = 0; k < o.fit.size(); ++k) {
    std::vector<double> boot;
    for (const auto& x : r.bootstrap_x) boot.push_back(x[k]);
    const Stats s = StatsOf(boot);
    json jk = {
        {"key", o.fit[k].key}, {"lo", o.fit[k].lo}, {"hi", o.fit[k].hi}, {"value", r.fit.x[k]}};
    if (!boot.empty()) {
      jk["bootstrap"] = {{"refits", boot.size()}, {"std", s.std}, {"p2_5", s.lo}, {"p97_5", s.hi}};
    }
    keys.push_back(jk);
  }
  j["fitted"] = keys;
  json cells = json::array();
  int err_ok = 0, ptrig_ok = 0, loo_err_ok = 0, loo_ptrig_ok = 0;
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    const ReferenceRow& ref = r.cells[i].ref;
    err_ok += ErrWithin(r.calibrated[i], ref);
    ptrig_ok += PtrigWithin(r.calibrated[i], ref);
    loo_err_ok += ErrWithin(r.loo[i], ref);
    loo_ptrig_ok += PtrigWithin(r.loo[i], ref);
    cells.push_back(
        {{"d_cm", ref.d_cm},
         {"v_mps", ref.v_mps},
         {"reference", {{"ptrig_pct", ref.ptrig_pct}, {"err_cm", ref.err_cm}, {"t_ms", ref.t_ms}}},
         {"uncalibrated", ScoreJson(r.uncalibrated[i])},
         {"calibrated", ScoreJson(r.calibrated[i])},
         {"left_out", ScoreJson(r.loo[i])}});
  }
  j["cells"] = cells;
  const int n = static_cast<int>(r.cells.size());
  j["criteria"] = {{"cells", n},
                   {"err_within_30pct", err_ok},
                   {"ptrig_within_5pt", ptrig_ok},
                   {"left_out_err_within_30pct", loo_err_ok},
                   {"left_out_ptrig_within_5pt", loo_ptrig_ok}};
  j["t_fit"] = {{"reference", DelayFit(r.cells, nullptr)},
                {"uncalibrated", DelayFit(r.cells, &r.uncalibrated)},
                {"calibrated", DelayFit(r.cells, &r.calibrated)}};
  j["build"] = BuildGitCommit();
  return j;
}

std::string CalibratedYaml(const Experiment& e, const CalibrateOptions& o,
                           const CalibrationResults& r, const json& fit) {
  std::ostringstream y;
  y << "# silbench calibrate: the bench of experiment " << e.name << " (" << e.path
    << ")\n# fitted to " << fit.value("reference_file", std::string()) << " over " << r.cells.size()
    << " cells, " << (o.quick ? e.quick_targets : e.targets) << " targets per cell; objective "
    << F("%.4g", r.fit.objective) << " (uncalibrated " << F("%.4g", r.objective_uncalibrated)
    << ").\n"
    << "# Use: silbench sweep EXPERIMENT --set-file calibrated.yaml (also silbench run and "
       "check).\nset:\n";
  for (const std::string& s : o.set) {
    const auto eq = s.find('=');
    y << "  " << s.substr(0, eq) << ": " << s.substr(eq + 1) << "   # fixed (--set)\n";
  }
  bool error_model = false;
  for (const FitKey& k : o.fit)
    error_model |= k.key.rfind("perception.detector.error_model.", 0) == 0;
  if (error_model) y << "  perception.detector.error_model.enabled: true\n";
  for (std::size_t k = 0; k < o.fit.size(); ++k) {
    y << "  " << o.fit[k].key << ": " << Shortest(r.fit.x[k]) << "   # fitted in ["
      << Shortest(o.fit[k].lo) << ", " << Shortest(o.fit[k].hi) << "]";
    const json& b = fit["fitted"][k];
    if (b.contains("bootstrap")) {
      y << ", bootstrap std " << F("%.3g", b["bootstrap"]["std"].get<double>()) << " over "
        << b["bootstrap"]["refits"].get<int>() << " refits";
    }
    y << "\n";
  }
  return y.str();
}

std::string Cell(double v, const char* fmt) { return std::isfinite(v) ? F(fmt, v) : ""; }

std::string CellsCsv(const CalibrationResults& r) {
  std::ostringstream c;
  c << "d_cm,v_mps,ref_ptrig_pct,ref_err_cm,ref_t_ms,uncal_ptrig_pct,uncal_err_cm,uncal_t_ms,"
       "cal_ptrig_pct,cal_err_cm,cal_t_ms,cal_err_within_30pct,cal_ptrig_within_5pt,"
       "loo_ptrig_pct,loo_err_cm,loo_err_within_30pct,loo_ptrig_within_5pt\n";
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    const ReferenceRow& ref = r.cells[i].ref;
    const CellScore &u = r.uncalibrated[i], &k = r.calibrated[i], &l = r.loo[i];
    c << F("%g", ref.d_cm) << ',' << F("%g", ref.v_mps) << ',' << F("%g", ref.ptrig_pct) << ','
      << F("%g", ref.err_cm) << ',' << F("%g", ref.t_ms) << ',' << Cell(PtrigPct(u), "%.4g") << ','
      << Cell(ErrCm(u), "%.4g") << ',' << Cell(TMs(u), "%.4g") << ',' << Cell(PtrigPct(k), "%.4g")
      << ',' << Cell(ErrCm(k), "%.4g") << ',' << Cell(TMs(k), "%.4g") << ',' << ErrWithin(k, ref)
      << ',' << PtrigWithin(k, ref) << ',' << Cell(PtrigPct(l), "%.4g") << ','
      << Cell(ErrCm(l), "%.4g") << ',' << ErrWithin(l, ref) << ',' << PtrigWithin(l, ref) << '\n';
  }
  return c.str();
}

std::string LooCsv(const CalibrateOptions& o, const CalibrationResults& r) {
  std::ostringstream c;
  c << "d_cm,v_mps,ref_ptrig_pct,ref_err_cm,pred_ptrig_pct,pred_err_cm,err_rel,ptrig_diff_pt";
  for (const FitKey& k : o.fit) c << ',' << k.key;
  c << '\n';
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    const ReferenceRow& ref = r.cells[i].ref;
    const CellScore& l = r.loo[i];
    c << F("%g", ref.d_cm) << ',' << F("%g", ref.v_mps) << ',' << F("%g", ref.ptrig_pct) << ','
      << F("%g", ref.err_cm) << ',' << Cell(PtrigPct(l), "%.4g") << ',' << Cell(ErrCm(l), "%.4g")
      << ',' << Cell((ErrCm(l) - ref.err_cm) / ref.err_cm, "%.3f") << ','
      << F("%.1f", PtrigPct(l) - ref.ptrig_pct);
    for (double x : r.loo_x[i]) c << ',' << Shortest(x);
    c << '\n';
  }
  return c.str();
}

// One metric per diameter over speed: the reference dashed, uncalibrated and calibrated solid.
LineChart MetricChart(const CalibrationResults& r, const char* title, const char* y_label,
                      double (*metric)(const CellScore&), double ReferenceRow::*ref_metric) {
  LineChart ch;
  ch.title = title;
  ch.x_label = "belt speed v (m/s)";
  ch.y_label = y_label;
  std::vector<double> ds;
  for (const MatchedCell& c : r.cells) {
    if (std::find(ds.begin(), ds.end(), c.ref.d_cm) == ds.end()) ds.push_back(c.ref.d_cm);
  }
  std::sort(ds.begin(), ds.end());
  for (std::size_t k = 0; k < ds.size(); ++k) {
    PlotSeries ref{
        "reference d=" + F("%g", ds[k]) + " cm", {}, {}, SeriesColor(static_cast<int>(k)), true};
    PlotSeries cal{
        "calibrated d=" + F("%g", ds[k]) + " cm", {}, {}, SeriesColor(static_cast<int>(k)), false};
    PlotSeries unc{"uncalibrated d=" + F("%g", ds[k]) + " cm", {}, {}, {160, 160, 160}, false};
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < r.cells.size(); ++i) {
      if (r.cells[i].ref.d_cm == ds[k]) idx.push_back(i);
    }
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return r.cells[a].ref.v_mps < r.cells[b].ref.v_mps;
    });
    for (std::size_t i : idx) {
      const double v = r.cells[i].ref.v_mps;
      ref.x.push_back(v);
      ref.y.push_back(r.cells[i].ref.*ref_metric);
      if (std::isfinite(metric(r.calibrated[i]))) {
        cal.x.push_back(v);
        cal.y.push_back(metric(r.calibrated[i]));
      }
      if (std::isfinite(metric(r.uncalibrated[i]))) {
        unc.x.push_back(v);
        unc.y.push_back(metric(r.uncalibrated[i]));
      }
    }
    ch.series.push_back(ref);
    ch.series.push_back(cal);
    ch.series.push_back(unc);
  }
  return ch;
}

void WritePlots(const CalibrationResults& r, const fs::path& dir) {
  fs::create_directories(dir / "plots");
  auto png = [&](const char* name, const LineChart& c) {
    io::WriteFileAtomic((dir / "plots" / name).string(), io::EncodePngRgb8(DrawLineChart(c)));
  };
  png("err_vs_v.png", MetricChart(r, "Err per cell", "Err (cm)", ErrCm, &ReferenceRow::err_cm));
  LineChart p = MetricChart(r, "Ptrig per cell", "Ptrig (%)", PtrigPct, &ReferenceRow::ptrig_pct);
  p.y_from_zero = false;
  p.y_min = 50.0;
  p.y_max = 102.0;
  png("ptrig_vs_v.png", p);
  png("t_vs_v.png", MetricChart(r, "T = Err / v per cell", "T (ms)", TMs, &ReferenceRow::t_ms));
  LineChart conv;
  conv.title = "Main fit: best objective so far";
  conv.x_label = "evaluation";
  conv.y_label = "objective (log10)";
  conv.y_from_zero = false;
  PlotSeries s{"best", {}, {}, SeriesColor(0), false};
  for (const auto& [n, best] : r.history) {
    s.x.push_back(n);
    s.y.push_back(std::log10(std::max(best, 1e-6)));
  }
  conv.series.push_back(s);
  png("convergence.png", conv);
}

}  // namespace

void WriteCalibrationOutputs(const Experiment& e, const CalibrateOptions& o,
                             const CalibrationResults& r, const std::string& dir_name) {
  const fs::path dir(dir_name);
  json fit = FitJson(e, o, r);
  fit["reference_file"] =
      fs::path(o.reference_path.empty() ? e.reference_path : o.reference_path).filename().string();
  WritePlots(r, dir);
  io::WriteFileAtomic((dir / "fit.json").string(), fit.dump(2) + "\n");
  io::WriteFileAtomic((dir / "cells.csv").string(), CellsCsv(r));
  io::WriteFileAtomic((dir / "loo.csv").string(), LooCsv(o, r));
  std::ostringstream boot, hist;
  boot << "refit";
  for (const FitKey& k : o.fit) boot << ',' << k.key;
  boot << '\n';
  for (std::size_t b = 0; b < r.bootstrap_x.size(); ++b) {
    boot << b;
    for (double x : r.bootstrap_x[b]) boot << ',' << Shortest(x);
    boot << '\n';
  }
  io::WriteFileAtomic((dir / "bootstrap.csv").string(), boot.str());
  hist << "evaluation,best_objective\n";
  for (const auto& [n, best] : r.history) hist << n << ',' << Shortest(best) << '\n';
  io::WriteFileAtomic((dir / "history.csv").string(), hist.str());
  io::WriteFileAtomic((dir / "report.html").string(), CalibrationReportHtml(e, o, r, fit));
  io::WriteFileAtomic((dir / "calibrated.yaml").string(), CalibratedYaml(e, o, r, fit));
}

}  // namespace silbench::experiments
