// The sweep report's tables: results.csv, the results table of report.html (the paper's values
// beside the cells'), the rows of its table of T(d, v) fits, and the cells as the error budget
// reads them.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "silbench/bench/loop/trigger_scoring.h"
#include "sweep_report_internal.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string Ratio(double sim, double paper) {
  if (!(std::abs(paper) > 0.0)) return "&mdash;";
  return F("%.2f", sim / paper);
}

}  // namespace

std::string ResultsCsv(const Experiment& e, const std::vector<CellData>& cells) {
  std::ostringstream o;
  o << "cell";
  for (const std::string& k : e.grid_keys) o << ',' << CsvField(k);
  o << ",repeat,d_m,v_mps,triggered,total,ptrig,err_mean_m,err_std_m,t_mean_s,t_std_s,"
       "centre_offset_mean_m,centre_offset_std_m,measured,calibration_latency_s,false_triggers,"
       "id_switches,frames,frames_dropped,seed";
  for (const auto& [name, value] : bench::TrackingSummaryValues({})) o << ',' << name;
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
    for (const auto& [k, unused] : bench::TrackingSummaryValues({})) {
      o << ',';  // empty for a cell recorded before tracking metrics existed
      if (s.contains(k)) o << F("%.6f", s.at(k).get<double>());
    }
    o << '\n';
  }
  return o.str();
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

}  // namespace silbench::experiments
