#include "error_budget.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

#include "silbench/io/output_dir.h"

namespace silbench::experiments {
namespace {

struct VariantRow {
  const ExperimentVariant* variant = nullptr;
  int cells = 0;
  double ptrig = 0.0, err = 0.0, t = 0.0;              // means over the variant's cells
  std::map<std::pair<double, double>, double> err_at;  // (d, v) -> mean Err
};

std::vector<VariantRow> Rows(const Experiment& e, const std::vector<BudgetCell>& cells) {
  std::vector<VariantRow> rows;
  for (const ExperimentVariant& v : e.variants) {
    VariantRow r;
    r.variant = &v;
    std::map<std::pair<double, double>, std::pair<double, int>> at;
    for (const BudgetCell& c : cells) {
      if (c.variant != v.name) continue;
      ++r.cells;
      r.ptrig += c.ptrig;
      r.err += c.err_mean_m;
      r.t += c.t_mean_s;
      auto& a = at[{c.d_m, c.v_mps}];
      a.first += c.err_mean_m;
      ++a.second;
    }
    if (r.cells > 0) {
      r.ptrig /= r.cells;
      r.err /= r.cells;
      r.t /= r.cells;
    }
    for (const auto& [dv, sum] : at) r.err_at[dv] = sum.first / sum.second;
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string Overrides(const ExperimentVariant& v) {
  std::string s;
  for (const ExperimentParam& p : v.overrides) s += (s.empty() ? "" : " ") + p.key + "=" + p.value;
  return s.empty() ? "(the scene as it is)" : s;
}

std::string Num(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string ErrorBudgetCsv(const Experiment& e, const std::vector<BudgetCell>& cells) {
  const std::vector<VariantRow> rows = Rows(e, cells);
  std::ostringstream o;
  o << "variant,overrides,cells,ptrig_mean,err_mean_m,t_mean_s,d_ptrig,d_err_m,d_t_s";
  for (const auto& [dv, unused] : rows.front().err_at) {
    o << ",err_m_d" << Num("%g", dv.first) << "_v" << Num("%g", dv.second);
  }
  o << '\n';
  const VariantRow& ref = rows.front();
  for (const VariantRow& r : rows) {
    o << Csv(r.variant->name) << ',' << Csv(Overrides(*r.variant)) << ',' << r.cells << ','
      << Num("%.6f", r.ptrig) << ',' << Num("%.7f", r.err) << ',' << Num("%.7f", r.t) << ','
      << Num("%.6f", r.ptrig - ref.ptrig) << ',' << Num("%.7f", r.err - ref.err) << ','
      << Num("%.7f", r.t - ref.t);
    for (const auto& [dv, unused] : ref.err_at) {
      const auto it = r.err_at.find(dv);
      o << ',';
      if (it != r.err_at.end()) o << Num("%.7f", it->second);
    }
    o << '\n';
  }
  return o.str();
}

std::string ErrorBudgetHtml(const Experiment& e, const std::vector<BudgetCell>& cells) {
  const std::vector<VariantRow> rows = Rows(e, cells);
  const VariantRow& ref = rows.front();
  std::ostringstream h;
  h << "<h2>Error budget</h2>\n<p>Each variant runs the same cells, tubes and noise (paired) "
       "with the overrides shown; the change is against the first variant, <b>"
    << io::XmlEscape(ref.variant->name)
    << "</b>. A source whose removal lowers Err contributes that much of it (<a "
       "href=\"error_budget.csv\">error_budget.csv</a>).</p>\n<table><tr><th class=\"l\">"
       "variant</th><th class=\"l\">overrides</th><th>cells</th><th>Ptrig (%)</th>"
       "<th>&Delta;Ptrig</th><th>Err (cm)</th><th>&Delta;Err (cm)</th><th>T (ms)</th>"
       "<th>&Delta;T (ms)</th>";
  for (const auto& [dv, unused] : ref.err_at) {
    h << "<th>Err d=" << Num("%g", 100.0 * dv.first) << " cm v=" << Num("%g", dv.second) << "</th>";
  }
  h << "</tr>\n";
  for (const VariantRow& r : rows) {
    h << "<tr><td class=\"l\">" << io::XmlEscape(r.variant->name) << "</td><td class=\"l\">"
      << io::XmlEscape(Overrides(*r.variant)) << "</td><td>" << r.cells << "</td><td>"
      << Num("%.1f", 100.0 * r.ptrig) << "</td><td>" << Num("%+.1f", 100.0 * (r.ptrig - ref.ptrig))
      << "</td><td>" << Num("%.3f", 100.0 * r.err) << "</td><td>"
      << Num("%+.3f", 100.0 * (r.err - ref.err)) << "</td><td>" << Num("%.2f", 1000.0 * r.t)
      << "</td><td>" << Num("%+.2f", 1000.0 * (r.t - ref.t)) << "</td>";
    for (const auto& [dv, unused] : ref.err_at) {
      const auto it = r.err_at.find(dv);
      h << "<td>" << (it != r.err_at.end() ? Num("%.3f", 100.0 * it->second) : "&mdash;")
        << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

}  // namespace silbench::experiments
