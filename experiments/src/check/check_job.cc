// `silbench check` (check_job.h): the expectations resolved to cells before anything runs, the
// target run, each expectation evaluated, the table, check.json and JUnit XML.
#include "silbench/experiments/check/check_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "check/expectations.h"
#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/jobs/fruit_track_job.h"
#include "silbench/experiments/jobs/picking_job.h"
#include "silbench/experiments/jobs/preposition_job.h"
#include "silbench/experiments/jobs/run_job.h"
#include "silbench/experiments/sweep/experiment.h"
#include "silbench/experiments/sweep/sweep.h"
#include "silbench/io/output_dir.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Kind = CheckTarget;
using Metrics = std::map<std::string, std::map<std::string, double>>;  // cell -> metric -> value

void Numbers(const json& j, const std::vector<std::string>& names,
             std::map<std::string, double>* m) {
  for (const std::string& n : names) {
    if (j.contains(n) && j[n].is_number()) (*m)[n] = j[n].get<double>();
  }
}

// Means over no samples are not zero: they are NaN, and a check on them fails.
void NoSamples(std::map<std::string, double>* m, const char* count,
               std::initializer_list<const char*> means) {
  if (m->count(count) && (*m)[count] == 0.0) {
    for (const char* k : means) (*m)[k] = NAN;
  }
}

void NoRunSamples(std::map<std::string, double>* m) {
  NoSamples(m, "measured",
            {"err_mean_m", "err_std_m", "t_mean_s", "t_std_s", "centre_offset_mean_m",
             "centre_offset_std_m"});
}

// The run's metrics by the names of summary.json (kRunMetrics).
std::map<std::string, double> RunMetrics(const bench::RunSummary& s) {
  std::map<std::string, double> m;
  bench::VisitTriggerSummary(
      s, [&m](const char* name, auto value) { m[name] = static_cast<double>(value); });
  if (s.tracks_scored) {  // not for a stack that reports no tracks (events mode)
    for (const auto& [name, value] : bench::TrackingSummaryValues(s)) m[name] = value;
  }
  NoRunSamples(&m);
  return m;
}

Metrics RunTube(const std::string& target, const bench::SceneLoadOptions& load,
                const CheckOptions& o, const fs::path& dir, std::ostream& log) {
  RunJobOptions ro;
  ro.out_dir = (dir / "run").string();
  ro.progress = o.progress;
  return {{"run", RunMetrics(RunBenchJob(bench::LoadScene(target, load), ro, log).summary)}};
}

// An orchard scene: the pre-positioning over `views` trees (2 by default), cell preposition;
// the fruit tracking over `sequences` drives (1 by default), cell fruit_track.
Metrics RunOrchard(const bench::LitchiBenchConfig& config, int views, int sequences,
                   const CheckOptions& o, const fs::path& dir, std::ostream& log) {
  PrepositionJobOptions po;
  po.out_dir = (dir / "run").string();
  po.views = views > 0 ? views : 2;
  po.progress = o.progress;
  Metrics m;
  bench::FruitLocalisation fruits;
  for (const auto& [k, v] : PrepositionMetrics(RunPrepositionJob(config, po, log, &fruits)))
    m["preposition"][k] = v;
  if (config.preposition.rgbd) {
    for (const auto& [k, v] : bench::FruitMetrics(fruits)) m["preposition"][k] = v;
    NoSamples(&m["preposition"], "fruit_located_rate",
              {"fruit_err_m_mean", "fruit_err_m_median", "fruit_err_m_p90", "fruit_err_m_max"});
  }
  FruitTrackJobOptions fo;
  fo.out_dir = (dir / "fruit_track").string();
  fo.sequences = sequences > 0 ? sequences : 1;
  fo.progress = o.progress;
  for (const auto& [k, v] : FruitTrackMetrics(RunFruitTrackJob(config, fo, log))) {
    if (std::count(kFruitTrackMetrics.begin(), kFruitTrackMetrics.end(), k))
      m["fruit_track"][k] = v;
  }
  NoSamples(&m["preposition"], "scored",
            {"abs_err_m_max", "abs_err_m_mean", "abs_err_m_std", "abs_err_m_median",
             "abs_err_m_p90", "rel_err_mean", "rel_err_max", "err_3d_m_mean", "err_3d_m_p90"});
  return m;
}

Metrics RunLitchi(const std::string& target, const bench::SceneLoadOptions& load,
                  const Expectations& x, const CheckOptions& o, const fs::path& dir,
                  std::ostream& log) {
  const bench::LitchiBenchConfig config = bench::LoadLitchiScene(target, load);
  if (config.orchard.enabled) return RunOrchard(config, x.views, x.sequences, o, dir, log);
  const int clusters = x.clusters;
  PickingJobOptions po;
  po.out_dir = (dir / "run").string();
  po.clusters = clusters > 0 ? clusters : 10;
  po.progress = o.progress;
  po.jobs = o.jobs;
  bench::FruitLocalisation fruits;
  const std::vector<bench::PickingRecord> rows = RunPickingJob(config, po, log, &fruits);
  Metrics m;
  for (const auto& [method, records] : bench::ByMethod(rows)) {
    std::map<std::string, double>& c = m[method];
    for (const auto& [k, v] : bench::PickingMethodMetrics(records)) c[k] = v;
    NoSamples(&c, "found_rate", {"err_px_mean", "err_px_median", "err_px_p90", "err_px_max"});
    NoSamples(&c, "stereo_matched_rate",
              {"err_m_mean", "err_m_median", "err_m_p90", "err_m_max", "err_m_std", "rel_err_mean",
               "rel_err_max"});
    NoSamples(&c, "rgbd_found_rate",
              {"rgbd_err_m_mean", "rgbd_err_m_median", "rgbd_err_m_p90", "rgbd_err_m_max"});
  }
  const bench::PickingOverall overall = bench::SummariseClusters(rows);
  m["overall"] = {{"settled", overall.settled}, {"type_b_fraction", overall.type_b_fraction}};
  for (const auto& [k, v] : bench::FruitMetrics(fruits)) m["overall"][k] = v;
  NoSamples(&m["overall"], "fruit_located_rate",
            {"fruit_err_m_mean", "fruit_err_m_median", "fruit_err_m_p90", "fruit_err_m_max"});
  return m;
}

// Each cell's metrics from its cell.json (written by the sweep's workers), and "overall": counts
// summed, ptrig pooled, the rest averaged over the cells that have them.
Metrics RunExperiment(const std::string& target, bool quick, const CheckOptions& o,
                      const fs::path& dir, std::ostream& log) {
  Experiment e = LoadExperiment(target);
  if (!o.set_file.empty()) AddSetFile(o.set_file, &e);
  SweepOptions so;
  so.out_dir = (dir / "sweep").string();
  so.quick = quick;
  so.jobs = o.jobs;
  so.progress = o.progress;
  const SweepOutcome outcome = RunSweep(e, so, log);
  if (outcome.failed > 0) throw std::runtime_error("the sweep had failed cells");
  Metrics m;
  std::map<std::string, double> sums, counts;
  for (const ExperimentCell& cell : e.cells) {
    const json c =
        json::parse(io::ReadFile((dir / "sweep" / "cells" / cell.slug / "cell.json").string()));
    Numbers(c.at("summary"), kRunMetrics, &m[cell.slug]);
    NoRunSamples(&m[cell.slug]);
    for (const auto& [k, v] : m[cell.slug]) {
      if (!std::isfinite(v)) continue;  // a cell without samples does not pull a mean down
      sums[k] += v;
      counts[k] += 1.0;
    }
  }
  for (const std::string& k : kRunMetrics) {
    m["overall"][k] = counts[k] == 0.0 ? NAN : kSummed.count(k) ? sums[k] : sums[k] / counts[k];
  }
  if (sums["total"] > 0) m["overall"]["ptrig"] = sums["triggered"] / sums["total"];
  return m;
}

// The scene's overrides: the --set-file's, then the expectations' `set:` (a bad value is
// reported at its line of the expectations file).
bench::SceneLoadOptions LoadOptionsOf(Kind kind, const Expectations& x, const CheckOptions& o) {
  bench::SceneLoadOptions load;
  if (!o.set_file.empty()) bench::AddSetFile(o.set_file, &load);
  for (std::size_t i = 0; i < x.set.size(); ++i) {
    load.overrides.push_back(x.set[i]);
    load.override_origins[x.set[i].substr(0, x.set[i].find('='))] = {x.path, x.set_lines[i]};
  }
  if (kind == Kind::kTube && x.targets > 0)
    load.overrides.push_back("targets.count=" + std::to_string(x.targets));
  return load;
}

// Loads the target as the run will (an InputError before anything is written).
void PreloadTarget(Kind kind, const std::string& target, const Expectations& x,
                   const CheckOptions& o) {
  if (kind == Kind::kTube) (void)bench::LoadScene(target, LoadOptionsOf(kind, x, o));
  if (kind == Kind::kLitchi) (void)bench::LoadLitchiScene(target, LoadOptionsOf(kind, x, o));
}

Metrics RunTarget(Kind kind, const std::string& target, const Expectations& x,
                  const CheckOptions& o, const fs::path& dir, std::ostream& log) {
  const bench::SceneLoadOptions load = LoadOptionsOf(kind, x, o);
  if (kind == Kind::kTube) return RunTube(target, load, o, dir, log);
  if (kind == Kind::kLitchi) return RunLitchi(target, load, x, o, dir, log);
  return RunExperiment(target, x.quick, o, dir, log);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The cells a target will have, known before it runs: the cell name -> the metrics it carries.
std::map<std::string, std::vector<std::string>> CellsOf(
    Kind kind, const std::string& target, const CheckOptions& o, bool orchard,
    std::map<std::string, std::string>* by_key) {
  std::map<std::string, std::vector<std::string>> cells;
  if (kind == Kind::kTube) {
    cells["run"] = kRunMetrics;
  } else if (kind == Kind::kLitchi && orchard) {
    cells["preposition"] = kPrepositionMetrics;
    cells["fruit_track"] = kFruitTrackMetrics;
  } else if (kind == Kind::kLitchi) {
    cells["kmeans_harris"] = kPickingMetrics;
    cells["midline"] = kPickingMetrics;
    cells["normals"] = kPickingMetrics;
    cells["overall"] = kPickingOverall;
  } else {
    const Experiment e = LoadExperiment(target);
    for (const ExperimentCell& cell : e.cells) {
      cells[cell.slug] = kRunMetrics;
      (*by_key)[cell.key] = cell.slug;
    }
    cells["overall"] = kRunMetrics;
  }
  (void)o;
  return cells;
}

struct Planned {
  const Check* check;
  std::string cell;
};

// Every check's cells, resolved before anything runs.
std::vector<Planned> PlanChecks(Kind kind, const Expectations& x, const CheckOptions& o) {
  std::map<std::string, std::string> by_key;
  // A litchi scene with an orchard: section runs the pre-positioning.
  const bool orchard = kind == Kind::kLitchi &&
                       bench::LoadLitchiScene(o.target, LoadOptionsOf(kind, x, o)).orchard.enabled;
  const auto cells_of = CellsOf(kind, o.target, o, orchard, &by_key);
  const std::string default_cell = kind == Kind::kTube ? "run" : "each";
  std::vector<Planned> plan;
  for (std::size_t i = 0; i < x.checks.size(); ++i) {
    const Check& c = x.checks[i];
    const std::string key = "checks[" + std::to_string(i) + "].cell";
    std::string want = c.cell.empty() ? default_cell : c.cell;
    if (kind == Kind::kTube && want == "overall") want = "run";
    if (by_key.count(want)) want = by_key[want];
    const auto carries = [&](const std::string& cell) {
      const auto& m = cells_of.at(cell);
      return std::find(m.begin(), m.end(), c.metric) != m.end();
    };
    std::vector<std::string> cells;
    if (want == "each") {
      for (const auto& [name, metrics] : cells_of) {
        if (name != "overall" && carries(name)) cells.push_back(name);
      }
      if (cells.empty() && cells_of.count("overall") && carries("overall")) cells = {"overall"};
    } else {
      if (!cells_of.count(want)) {
        std::string list;
        for (const auto& [name, metrics] : cells_of) list += (list.empty() ? "" : ", ") + name;
        throw InputError(o.expect, key, c.line,
                         "no cell '" + want + "' in this target; cells: " + list + ", each");
      }
      if (carries(want)) cells.push_back(want);
    }
    if (cells.empty()) {
      throw InputError(o.expect, key, c.line,
                       "no cell '" + want + "' carries the metric " + c.metric);
    }
    for (const std::string& cell : cells) plan.push_back({&c, cell});
  }
  return plan;
}

// The baseline file, with a number for every baseline check (before anything runs).
json LoadBaseline(const Expectations& x, const std::vector<Planned>& plan) {
  json baseline;
  try {
    baseline = json::parse(io::ReadFile(x.baseline));
  } catch (const std::exception& e) {
    throw InputError(
        x.baseline, "baseline", 0,
        std::string("cannot read the baseline (write one with --update-baseline): ") + e.what());
  }
  for (const Planned& p : plan) {
    if (!p.check->baseline) continue;
    const json* v = nullptr;
    if (baseline.is_object() && baseline.contains("cells") && baseline["cells"].is_object() &&
        baseline["cells"].contains(p.cell) && baseline["cells"][p.cell].is_object() &&
        baseline["cells"][p.cell].contains(p.check->metric)) {
      v = &baseline["cells"][p.cell][p.check->metric];
    }
    if (!v || !v->is_number()) {
      throw InputError(x.baseline, p.cell + "." + p.check->metric, 0,
                       "not a number in the baseline (write one with --update-baseline)");
    }
  }
  return baseline;
}

struct Verdicts {
  json results = json::array();
  int failed = 0;
  std::string table;
};

Verdicts Evaluate(const std::vector<Planned>& plan, const Metrics& metrics, const json& baseline) {
  Verdicts v;
  char row[400];
  std::snprintf(row, sizeof row, "%-28s %-40s %-26s %-12s %s\n", "metric", "cell", "expected",
                "got", "verdict");
  v.table += row;
  for (const Planned& p : plan) {
    const Check& c = *p.check;
    {
      const std::string& cell = p.cell;
      // A metric without samples (nothing measured, nothing matched) is NaN: it fails.
      double got = NAN;
      if (metrics.count(cell)) {
        const auto it = metrics.at(cell).find(c.metric);
        if (it != metrics.at(cell).end()) got = it->second;
      }
      bool ok = std::isfinite(got);
      std::string expected;
      if (c.has_min) {
        ok = ok && got >= c.min;
        expected += ">= " + Num(c.min);
      }
      if (c.has_max) {
        ok = ok && got <= c.max;
        expected += std::string(expected.empty() ? "" : ", ") + "<= " + Num(c.max);
      }
      double base = NAN;
      if (c.baseline) {
        const json& v = baseline["cells"][cell][c.metric];  // checked before the run
        if (v.is_number()) base = v.get<double>();
        const double tol = c.absolute + c.relative * std::abs(base);
        ok = ok && std::abs(got - base) <= tol;
        expected += std::string(expected.empty() ? "" : ", ") + Num(base) + " +- " + Num(tol);
      }
      v.failed += !ok;
      std::snprintf(row, sizeof row, "%-28s %-40s %-26s %-12s %s\n", c.metric.c_str(), cell.c_str(),
                    expected.c_str(), Num(got).c_str(), ok ? "ok" : "FAIL");
      v.table += row;
      json r = {{"metric", c.metric}, {"cell", cell}, {"expected", expected},
                {"got", got},         {"passed", ok}, {"line", c.line}};
      if (c.has_min) r["min"] = c.min;
      if (c.has_max) r["max"] = c.max;
      if (c.baseline) r["baseline"] = base;
      v.results.push_back(r);
    }
  }
  return v;
}

void WriteJunit(const CheckOptions& o, const Verdicts& v) {
  const json& results = v.results;
  const int total = static_cast<int>(results.size());
  const int failed = v.failed;
  {
    std::ostringstream xml;
    xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n<testsuite name=\""
        << io::XmlEscape("silbench check " + o.target) << "\" tests=\"" << total << "\" failures=\""
        << failed << "\" errors=\"0\" skipped=\"0\">\n";
    for (const json& r : results) {
      // The expectation in the name keeps two checks of one metric and cell apart.
      xml << "  <testcase classname=\"" << io::XmlEscape(r["cell"]) << "\" name=\""
          << io::XmlEscape(r["metric"].get<std::string>() + " " + r["expected"].get<std::string>())
          << "\">";
      if (!r["passed"].get<bool>()) {
        xml << "<failure message=\""
            << io::XmlEscape(r["metric"].get<std::string>() + " = " +
                             (r["got"].is_number() ? Num(r["got"].get<double>()) : "no value") +
                             ", expected " + r["expected"].get<std::string>())
            << "\"/>";
      }
      xml << "</testcase>\n";
    }
    xml << "</testsuite>\n</testsuites>\n";
    io::WriteFileAtomic(o.junit, xml.str());
  }
}

}  // namespace

int RunCheck(const CheckOptions& o, std::ostream& out) {
  const Kind kind = CheckTargetOf(o.target);
  const Expectations x = LoadExpectations(o.expect, kind);
  if (o.update_baseline && x.baseline.empty()) {
    throw InputError(o.expect, "baseline", 0, "--update-baseline needs the file's baseline: key");
  }
  const std::vector<Planned> plan = PlanChecks(kind, x, o);
  const bool needs_baseline =
      std::any_of(x.checks.begin(), x.checks.end(), [](const Check& c) { return c.baseline; });
  json baseline = needs_baseline && !o.update_baseline ? LoadBaseline(x, plan) : json();
  if (!o.junit.empty()) {
    const fs::path parent = fs::absolute(o.junit).parent_path();
    if (!fs::is_directory(parent))
      throw InputError("--junit", "--junit", 0, "no such folder: " + parent.string());
  }
  io::CheckOutputDirUsable(o.out_dir);
  PreloadTarget(kind, o.target, x, o);
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  const Metrics metrics = RunTarget(kind, o.target, x, o, dir, out);
  if (o.update_baseline) {
    json b = {{"target", o.target}, {"cells", metrics}};
    fs::create_directories(fs::absolute(x.baseline).parent_path());
    io::WriteFileAtomic(x.baseline, b.dump(2) + "\n");
    baseline = b;
    out << "baseline written: " << x.baseline << "\n";
  }
  const Verdicts v = Evaluate(plan, metrics, baseline);
  out << v.table;
  const int total = static_cast<int>(v.results.size());
  out << (v.failed == 0 ? "check passed: " : "check FAILED: ") << total - v.failed << "/" << total
      << " expectations hold\n";
  const json report = {{"target", o.target},
                       {"expectations", o.expect},
                       {"passed", v.failed == 0},
                       {"checks", v.results},
                       {"metrics", metrics}};
  io::WriteFileAtomic((dir / "check.json").string(), report.dump(2) + "\n");
  if (!o.junit.empty()) WriteJunit(o, v);
  return v.failed == 0 ? 0 : 1;
}

}  // namespace silbench::experiments
