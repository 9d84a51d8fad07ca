// report.html of silbench calibrate: what was fitted, how well, and how well it predicts.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "calibrate/calibrate_internal.h"
#include "silbench/io/output_dir.h"

namespace silbench::experiments {
namespace {

using json = nlohmann::ordered_json;

std::string H(const std::string& s) { return io::XmlEscape(s); }

std::string N(const json& v, const char* fmt) {
  if (!v.is_number()) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v.get<double>());
  return buf;
}

std::string Mark(bool ok) { return ok ? " class=\"ok\"" : " class=\"bad\""; }

std::string FitRow(const char* name, const json& f) {
  std::ostringstream h;
  h << "<tr><td>" << name << "</td>";
  if (f.contains("r2")) {
    h << "<td>" << N(f["r2"], "%.3f") << "</td><td>" << N(f["pearson_d"], "%+.3f") << "</td><td>"
      << N(f["pearson_v"], "%+.3f") << "</td>";
  } else {
    h << "<td colspan=\"3\">not fitted: " << H(f.value("reason", std::string("?"))) << "</td>";
  }
  return h.str() + "</tr>\n";
}

}  // namespace

std::string CalibrationReportHtml(const Experiment& e, const CalibrateOptions& o,
                                  const CalibrationResults& r, const json& fit) {
  std::ostringstream h;
  const json& crit = fit["criteria"];
  h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>silbench calibrate: "
    << H(e.name) << "</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
    << "text-align:right}th{background:#eee}.ok{background:#dfd}.bad{background:#fdd}"
    << "img{max-width:49%}</style></head><body>\n";
  h << "<h1>Calibration of " << H(e.name) << " to " << H(fit["reference_file"].get<std::string>())
    << "</h1>\n<p>" << r.cells.size() << " reference cells, " << fit["targets_per_cell"].get<int>()
    << " targets per cell, mode <b>" << fit["mode"].get<std::string>() << "</b> ("
    << (r.replayed ? "every evaluation replays the recorded detector outputs"
                   : "every evaluation runs the cells")
    << "), " << r.total_evaluations << " evaluations. Objective (mean over the cells of "
    << "((Err &minus; ref) / 0.3 ref)&sup2; + ((Ptrig &minus; ref) / 5 pt)&sup2;): <b>"
    << N(fit["objective"], "%.4g") << "</b>, uncalibrated "
    << N(fit["objective_uncalibrated"], "%.4g") << ". Build " << H(fit["build"].get<std::string>())
    << ".</p>\n";
  h << "<h2>Fitted values</h2>\n<table><tr><th>key</th><th>range</th><th>value</th>"
    << "<th>bootstrap std</th><th>95 % interval</th></tr>\n";
  for (const json& k : fit["fitted"]) {
    h << "<tr><td style=\"text-align:left\">" << H(k["key"].get<std::string>()) << "</td><td>"
      << N(k["lo"], "%g") << " .. " << N(k["hi"], "%g") << "</td><td>" << N(k["value"], "%.5g")
      << "</td>";
    if (k.contains("bootstrap")) {
      h << "<td>" << N(k["bootstrap"]["std"], "%.3g") << "</td><td>"
        << N(k["bootstrap"]["p2_5"], "%.4g") << " .. " << N(k["bootstrap"]["p97_5"], "%.4g")
        << "</td>";
    } else {
      h << "<td colspan=\"2\">no bootstrap</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p>Use: <code>silbench sweep " << H(e.path)
    << " --set-file calibrated.yaml</code>. The bootstrap refits the cells resampled with "
       "replacement"
    << (r.replayed ? "" : " (in simulate mode: the best evaluated point per resample)")
    << ".</p>\n";
  h << "<h2>Per cell</h2>\n<p>Within tolerance: Err &plusmn;30 % in "
    << crit["err_within_30pct"].get<int>() << " of " << crit["cells"].get<int>()
    << " cells, Ptrig &plusmn;5 points in " << crit["ptrig_within_5pt"].get<int>() << " of "
    << crit["cells"].get<int>() << ". Left-out predictions (each cell by a fit on the others): Err "
    << crit["left_out_err_within_30pct"].get<int>() << ", Ptrig "
    << crit["left_out_ptrig_within_5pt"].get<int>() << ".</p>\n";
  h << "<table><tr><th rowspan=\"2\">d (cm)</th><th rowspan=\"2\">v (m/s)</th>"
    << "<th colspan=\"3\">reference</th><th colspan=\"3\">uncalibrated</th>"
    << "<th colspan=\"3\">calibrated</th><th colspan=\"2\">left out</th></tr><tr>";
  for (int i = 0; i < 3; ++i) h << "<th>Ptrig %</th><th>Err cm</th><th>T ms</th>";
  h << "<th>Ptrig %</th><th>Err cm</th></tr>\n";
  for (const json& c : fit["cells"]) {
    const json &ref = c["reference"], &cal = c["calibrated"], &lo = c["left_out"];
    auto err_ok = [&](const json& s) {
      return s["err_cm"].is_number() &&
             std::abs(s["err_cm"].get<double>() - ref["err_cm"].get<double>()) <=
                 0.3 * ref["err_cm"].get<double>();
    };
    auto p_ok = [&](const json& s) {
      return std::abs(s["ptrig_pct"].get<double>() - ref["ptrig_pct"].get<double>()) <= 5.0 + 1e-9;
    };
    h << "<tr><td>" << N(c["d_cm"], "%g") << "</td><td>" << N(c["v_mps"], "%g") << "</td><td>"
      << N(ref["ptrig_pct"], "%g") << "</td><td>" << N(ref["err_cm"], "%.2f") << "</td><td>"
      << N(ref["t_ms"], "%g") << "</td>";
    const json& u = c["uncalibrated"];
    h << "<td>" << N(u["ptrig_pct"], "%.0f") << "</td><td>" << N(u["err_cm"], "%.2f") << "</td><td>"
      << N(u["t_ms"], "%.0f") << "</td>";
    h << "<td" << Mark(p_ok(cal)) << ">" << N(cal["ptrig_pct"], "%.0f") << "</td><td"
      << Mark(err_ok(cal)) << ">" << N(cal["err_cm"], "%.2f") << "</td><td>"
      << N(cal["t_ms"], "%.0f") << "</td>";
    h << "<td" << Mark(p_ok(lo)) << ">" << N(lo["ptrig_pct"], "%.0f") << "</td><td"
      << Mark(err_ok(lo)) << ">" << N(lo["err_cm"], "%.2f") << "</td></tr>\n";
  }
  h << "</table>\n<h2>T(d, v) = Err / v, quadratic regression over the cells</h2>\n"
    << "<table><tr><th></th><th>R&sup2;</th><th>Pearson d,T</th><th>Pearson v,T</th></tr>\n"
    << FitRow("reference", fit["t_fit"]["reference"])
    << FitRow("uncalibrated", fit["t_fit"]["uncalibrated"])
    << FitRow("calibrated", fit["t_fit"]["calibrated"]) << "</table>\n";
  h << "<h2>Plots</h2>\n<p>Dashed: the reference; solid: calibrated; grey: uncalibrated.</p>\n";
  for (const char* p : {"err_vs_v", "ptrig_vs_v", "t_vs_v", "convergence"}) {
    h << "<img src=\"plots/" << p << ".png\" alt=\"" << p << "\">\n";
  }
  h << "<p>Files: calibrated.yaml, fit.json, cells.csv, loo.csv, bootstrap.csv, history.csv. "
    << "Fitted keys: ";
  for (std::size_t k = 0; k < o.fit.size(); ++k) h << (k ? ", " : "") << H(o.fit[k].key);
  h << ".</p>\n</body></html>\n";
  return h.str();
}

}  // namespace silbench::experiments
