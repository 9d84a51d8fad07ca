// The sweep's results, regression, plots, report and manifest, built from the cell files alone.
// Here: the cells read back, report.html and MANIFEST.sha256; the tables, the T(d, v) regression
// and the plots are in sweep_tables.cc, sweep_regression.cc and sweep_plots.cc.
#include "silbench/experiments/sweep/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "error_budget.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/report/regression.h"
#include "silbench/io/output_dir.h"
#include "silbench/sim/physics_engine.h"
#include "sweep_report_internal.h"

namespace silbench::experiments {

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Html(const std::string& s) { return io::XmlEscape(s); }

std::string ParamValue(const ExperimentCell& c, const std::string& key) {
  for (const ExperimentParam& p : c.params)
    if (p.key == key) return p.value;
  return "";
}

std::string OtherKeysLabel(const Experiment& e, const ExperimentCell& c,
                           const std::vector<std::string>& shown, bool with_keys) {
  std::string label;
  for (const std::string& k : e.grid_keys) {
    if (std::find(shown.begin(), shown.end(), k) != shown.end()) continue;
    const std::size_t dot = k.rfind('.');
    const std::string name = dot == std::string::npos ? k : k.substr(dot + 1);
    label += (label.empty() ? "" : ", ") + (with_keys ? name + " = " : "") + ParamValue(c, k);
  }
  return label;
}

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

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
  if (!e.variants.empty()) {
    h << VariantsByCellHtml(e, BudgetCells(cells)) << ErrorBudgetHtml(e, BudgetCells(cells));
  }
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
