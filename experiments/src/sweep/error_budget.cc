#include "error_budget.h"

#include <array>
#include <cmath>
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

std::string VariantsByCellHtml(const Experiment& e, const std::vector<BudgetCell>& cells) {
  if (e.reference.empty() || e.variants.empty()) return "";
  // (d, v) -> variant -> (Ptrig, Err, count), means over repeats.
  std::map<std::pair<double, double>, std::map<std::string, std::array<double, 3>>> at;
  for (const BudgetCell& c : cells) {
    std::array<double, 3>& a = at[{c.d_m, c.v_mps}][c.variant];
    a[0] += c.ptrig;
    a[1] += c.err_mean_m;
    a[2] += 1.0;
  }
  const auto ref_of = [&](double d_m, double v) -> const ReferenceRow* {
    for (const ReferenceRow& r : e.reference) {
      if (std::abs(r.d_cm - 100.0 * d_m) < 1e-6 && std::abs(r.v_mps - v) < 1e-6) return &r;
    }
    return nullptr;
  };
  std::ostringstream h;
  h << "<h2>Per cell: the reference and each variant</h2>\n<p>Every (d, v) cell with the "
       "reference's Ptrig and Err beside each variant's; <b>bold</b>: within the tolerances a "
       "calibration is held to (Err within 30 % of the reference, Ptrig within 5 points).</p>\n"
       "<table><tr><th>d (cm)</th><th>v (m/s)</th><th class=\"paper\">Ptrig paper</th>";
  for (const ExperimentVariant& v : e.variants)
    h << "<th>Ptrig " << io::XmlEscape(v.name) << "</th>";
  h << "<th class=\"paper\">Err paper (cm)</th>";
  for (const ExperimentVariant& v : e.variants) h << "<th>Err " << io::XmlEscape(v.name) << "</th>";
  h << "</tr>\n";
  std::map<std::string, std::array<int, 2>> within;  // variant -> (Ptrig, Err) cells within
  int with_ref = 0;
  for (const auto& [dv, by] : at) {
    const ReferenceRow* ref = ref_of(dv.first, dv.second);
    if (!ref) continue;
    ++with_ref;
    h << "<tr><td>" << Num("%g", 100.0 * dv.first) << "</td><td>" << Num("%g", dv.second)
      << "</td><td class=\"paper\">" << Num("%.0f", ref->ptrig_pct) << "</td>";
    const auto cell = [&](const std::string& v, int what) -> std::string {
      const auto it = by.find(v);
      if (it == by.end()) return "<td>&mdash;</td>";
      const double n = it->second[2];
      const double value = what == 0 ? 100.0 * it->second[0] / n : 100.0 * it->second[1] / n;
      const bool ok = what == 0 ? std::abs(value - ref->ptrig_pct) <= 5.0
                                : std::abs(value - ref->err_cm) <= 0.3 * ref->err_cm;
      within[v][static_cast<std::size_t>(what)] += ok;
      const std::string text = Num(what == 0 ? "%.1f" : "%.2f", value);
      return "<td>" + (ok ? "<b>" + text + "</b>" : text) + "</td>";
    };
    for (const ExperimentVariant& v : e.variants) h << cell(v.name, 0);
    h << "<td class=\"paper\">" << Num("%.2f", ref->err_cm) << "</td>";
    for (const ExperimentVariant& v : e.variants) h << cell(v.name, 1);
    h << "</tr>\n";
  }
  h << "<tr><td colspan=\"3\">cells within</td>";
  for (const ExperimentVariant& v : e.variants)
    h << "<td>" << within[v.name][0] << " / " << with_ref << "</td>";
  h << "<td></td>";
  for (const ExperimentVariant& v : e.variants)
    h << "<td>" << within[v.name][1] << " / " << with_ref << "</td>";
  h << "</tr>\n</table>\n";
  return h.str();
}

}  // namespace silbench::experiments
