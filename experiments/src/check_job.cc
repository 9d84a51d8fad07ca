#include "silbench/experiments/check_job.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/experiments/experiment.h"
#include "silbench/io/output_dir.h"
#include "silbench/experiments/picking_job.h"
#include "silbench/experiments/run_job.h"
#include "silbench/experiments/sweep.h"
#include "silbench/experiments/scene/scene_loader.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

enum class Kind { kTube, kLitchi, kExperiment };

const std::vector<std::string> kRunMetrics = {"ptrig",
                                              "triggered",
                                              "total",
                                              "measured",
                                              "err_mean_m",
                                              "err_std_m",
                                              "t_mean_s",
                                              "t_std_s",
                                              "centre_offset_mean_m",
                                              "centre_offset_std_m",
                                              "calibration_latency_s",
                                              "false_triggers",
                                              "id_switches",
                                              "frames",
                                              "frames_dropped"};
const std::vector<std::string> kPickingMetrics = {
    "found_rate", "stereo_matched_rate", "success_r1", "success_r2",      "err_px_mean",
    "err_px_max", "err_m_mean",          "err_m_max",  "rgbd_found_rate", "rgbd_err_m_mean"};
const std::vector<std::string> kPickingOverall = {"settled", "type_b_fraction"};
const std::set<std::string> kSummed = {"triggered",   "total",  "measured",      "false_triggers",
                                       "id_switches", "frames", "frames_dropped"};

struct Check {
  std::string metric;
  std::string cell;  // "" = the target's default
  bool has_min = false, has_max = false, baseline = false;
  double min = 0.0, max = 0.0, relative = 0.0, absolute = 0.0;
  int line = 0;
};

struct Expectations {
  std::string path;
  int targets = 0, clusters = 0;
  bool quick = false;
  std::vector<std::string> set;
  std::string baseline;  // resolved path; empty: none
  double relative = 0.1, absolute = 0.0;
  std::vector<Check> checks;
};

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

template <typename T>
T Scalar(const std::string& file, const YAML::Node& n, const std::string& key, const char* what) {
  if (!n.IsScalar()) throw InputError(file, key, LineOf(n), std::string("expected ") + what);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file, key, LineOf(n),
                     std::string("expected ") + what + ", got '" + n.Scalar() + "'");
  }
}

void OnlyKeys(const std::string& file, const YAML::Node& map, const std::string& path,
              const std::set<std::string>& allowed) {
  if (!map.IsMap()) throw InputError(file, path, LineOf(map), "expected a map of keys");
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (allowed.count(k)) continue;
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(file, path.empty() ? k : path + "." + k, LineOf(kv.first),
                     "unknown key; allowed here: " + list);
  }
}

Expectations LoadExpectations(const std::string& path, Kind kind) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "", 0, "cannot read the expectations file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, "", e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  Expectations x;
  x.path = path;
  OnlyKeys(path, root, "",
           {"targets", "clusters", "quick", "set", "baseline", "tolerance", "checks"});
  if (root["targets"]) {
    x.targets = Scalar<int>(path, root["targets"], "targets", "an integer");
    if (x.targets < 1 || x.targets > 100000)
      throw InputError(path, "targets", LineOf(root["targets"]), "must be in [1, 100000]");
  }
  if (root["clusters"]) {
    x.clusters = Scalar<int>(path, root["clusters"], "clusters", "an integer");
    if (x.clusters < 1 || x.clusters > 100000)
      throw InputError(path, "clusters", LineOf(root["clusters"]), "must be in [1, 100000]");
  }
  if (root["quick"]) x.quick = Scalar<bool>(path, root["quick"], "quick", "true or false");
  const auto only_for = [&](const char* key, bool ok, const char* what) {
    if (root[key] && !ok)
      throw InputError(path, key, LineOf(root[key]), std::string("applies only to ") + what);
  };
  only_for("targets", kind == Kind::kTube, "a tube scene (an experiment sets its own)");
  only_for("clusters", kind == Kind::kLitchi, "a litchi scene");
  only_for("quick", kind == Kind::kExperiment, "an experiment");
  only_for("set", kind != Kind::kExperiment, "scenes (an experiment has its own set:)");
  if (const YAML::Node s = root["set"]) {
    if (!s.IsSequence()) throw InputError(path, "set", LineOf(s), "expected a list of key=value");
    for (const YAML::Node& v : s) x.set.push_back(Scalar<std::string>(path, v, "set", "key=value"));
  }
  if (root["baseline"]) {
    const std::string b = Scalar<std::string>(path, root["baseline"], "baseline", "a file name");
    x.baseline = (fs::path(path).parent_path() / b).lexically_normal().string();
  }
  if (const YAML::Node t = root["tolerance"]) {
    OnlyKeys(path, t, "tolerance", {"relative", "absolute"});
    if (t["relative"])
      x.relative = Scalar<double>(path, t["relative"], "tolerance.relative", "a number");
    if (t["absolute"])
      x.absolute = Scalar<double>(path, t["absolute"], "tolerance.absolute", "a number");
    if (!(x.relative >= 0.0) || !(x.absolute >= 0.0))
      throw InputError(path, "tolerance", LineOf(t), "tolerances must be >= 0");
  }
  const YAML::Node checks = root["checks"];
  if (!checks || !checks.IsSequence() || checks.size() == 0) {
    throw InputError(path, "checks", checks ? LineOf(checks) : 0,
                     "expected a non-empty list of checks ({metric: ..., min/max/baseline})");
  }
  const std::vector<std::string>& metrics = kind == Kind::kLitchi ? kPickingMetrics : kRunMetrics;
  for (std::size_t i = 0; i < checks.size(); ++i) {
    const YAML::Node c = checks[i];
    const std::string k = "checks[" + std::to_string(i) + "]";
    OnlyKeys(path, c, k, {"metric", "cell", "min", "max", "baseline", "relative", "absolute"});
    Check ch;
    ch.line = LineOf(c);
    ch.relative = x.relative;
    ch.absolute = x.absolute;
    if (!c["metric"]) throw InputError(path, k + ".metric", ch.line, "every check names a metric");
    ch.metric = Scalar<std::string>(path, c["metric"], k + ".metric", "a metric name");
    const bool known = std::count(metrics.begin(), metrics.end(), ch.metric) > 0 ||
                       (kind == Kind::kLitchi &&
                        std::count(kPickingOverall.begin(), kPickingOverall.end(), ch.metric));
    if (!known) {
      std::string list;
      for (const std::string& m : metrics) list += (list.empty() ? "" : ", ") + m;
      if (kind == Kind::kLitchi) list += ", settled, type_b_fraction (cell overall)";
      throw InputError(path, k + ".metric", LineOf(c["metric"]),
                       "unknown metric '" + ch.metric + "' for this target; known: " + list);
    }
    if (c["cell"]) ch.cell = Scalar<std::string>(path, c["cell"], k + ".cell", "a cell name");
    if (c["min"]) {
      ch.has_min = true;
      ch.min = Scalar<double>(path, c["min"], k + ".min", "a number");
    }
    if (c["max"]) {
      ch.has_max = true;
      ch.max = Scalar<double>(path, c["max"], k + ".max", "a number");
    }
    if (c["baseline"])
      ch.baseline = Scalar<bool>(path, c["baseline"], k + ".baseline", "true or false");
    if (c["relative"])
      ch.relative = Scalar<double>(path, c["relative"], k + ".relative", "a number");
    if (c["absolute"])
      ch.absolute = Scalar<double>(path, c["absolute"], k + ".absolute", "a number");
    for (double v : {ch.min, ch.max, ch.relative, ch.absolute}) {
      if (!std::isfinite(v)) throw InputError(path, k, ch.line, "numbers must be finite");
    }
    if (!ch.has_min && !ch.has_max && !ch.baseline) {
      throw InputError(path, k, ch.line, "a check needs min, max or baseline: true");
    }
    if (ch.has_min && ch.has_max && ch.min > ch.max)
      throw InputError(path, k + ".max", LineOf(c["max"]), "max is below min");
    if (ch.relative < 0.0 || ch.absolute < 0.0)
      throw InputError(path, k, ch.line, "tolerances must be >= 0");
    if (ch.baseline && x.baseline.empty())
      throw InputError(path, k + ".baseline", LineOf(c["baseline"]),
                       "a baseline check needs the file's baseline: key");
    x.checks.push_back(ch);
  }
  return x;
}

Kind KindOf(const std::string& target) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(target);
  } catch (const YAML::BadFile&) {
    throw InputError(target, "", 0, "cannot read the file");
  } catch (const YAML::Exception& e) {
    throw InputError(target, "", e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  if (root.IsMap() && (root["grid"] || root["cells"])) return Kind::kExperiment;
  return SceneBench(target) == Bench::kLitchi ? Kind::kLitchi : Kind::kTube;
}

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

Metrics RunTarget(Kind kind, const std::string& target, const Expectations& x,
                  const CheckOptions& o, const fs::path& dir, std::ostream& log) {
  Metrics m;
  SceneLoadOptions load;
  load.overrides = x.set;
  if (kind == Kind::kTube) {
    if (x.targets > 0) load.overrides.push_back("targets.count=" + std::to_string(x.targets));
    const TubeBenchConfig config = LoadScene(target, load);
    RunJobOptions ro;
    ro.out_dir = (dir / "run").string();
    ro.progress = o.progress;
    RunBenchJob(config, ro, log);
    const json s = json::parse(io::ReadFile((dir / "run" / "summary.json").string()));
    Numbers(s, kRunMetrics, &m["run"]);
    NoRunSamples(&m["run"]);
  } else if (kind == Kind::kLitchi) {
    const LitchiBenchConfig config = LoadLitchiScene(target, load);
    PickingJobOptions po;
    po.out_dir = (dir / "run").string();
    po.clusters = x.clusters > 0 ? x.clusters : 10;
    po.progress = o.progress;
    const auto rows = RunPickingJob(config, po, log);
    const json s = json::parse(PickingSummaryJson(config, rows));
    for (const auto& [method, values] : s["methods"].items()) {
      std::map<std::string, double>& c = m[method];
      Numbers(values, kPickingMetrics, &c);
      NoSamples(&c, "found_rate", {"err_px_mean", "err_px_max"});
      NoSamples(&c, "stereo_matched_rate", {"err_m_mean", "err_m_max"});
      NoSamples(&c, "rgbd_found_rate", {"rgbd_err_m_mean"});
    }
    Numbers(s, kPickingOverall, &m["overall"]);
  } else {
    const Experiment e = LoadExperiment(target);
    SweepOptions so;
    so.out_dir = (dir / "sweep").string();
    so.quick = x.quick;
    so.jobs = o.jobs;
    so.progress = o.progress;
    const SweepOutcome outcome = RunSweep(e, so, log);
    if (outcome.failed > 0) throw std::runtime_error("the sweep had failed cells");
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
  }
  return m;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

// The cells a target will have, known before it runs: the cell name -> the metrics it carries.
std::map<std::string, std::vector<std::string>> CellsOf(
    Kind kind, const std::string& target, const CheckOptions& o,
    std::map<std::string, std::string>* by_key) {
  std::map<std::string, std::vector<std::string>> cells;
  if (kind == Kind::kTube) {
    cells["run"] = kRunMetrics;
  } else if (kind == Kind::kLitchi) {
    cells["kmeans_harris"] = kPickingMetrics;
    cells["midline"] = kPickingMetrics;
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

int RunCheck(const CheckOptions& o, std::ostream& out) {
  const Kind kind = KindOf(o.target);
  const Expectations x = LoadExpectations(o.expect, kind);
  if (o.update_baseline && x.baseline.empty()) {
    throw InputError(o.expect, "baseline", 0, "--update-baseline needs the file's baseline: key");
  }
  // Every check's cells, resolved before anything runs.
  std::map<std::string, std::string> by_key;
  const auto cells_of = CellsOf(kind, o.target, o, &by_key);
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
  json baseline;
  const bool needs_baseline =
      std::any_of(x.checks.begin(), x.checks.end(), [](const Check& c) { return c.baseline; });
  if (needs_baseline && !o.update_baseline) {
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
  }
  if (!o.junit.empty()) {
    const fs::path parent = fs::absolute(o.junit).parent_path();
    if (!fs::is_directory(parent))
      throw InputError("--junit", "--junit", 0, "no such folder: " + parent.string());
  }
  io::CheckOutputDirUsable(o.out_dir);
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

  json results = json::array();
  int failed = 0;
  std::string table;
  char row[400];
  std::snprintf(row, sizeof row, "%-22s %-40s %-26s %-12s %s\n", "metric", "cell", "expected",
                "got", "verdict");
  table += row;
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
      failed += !ok;
      std::snprintf(row, sizeof row, "%-22s %-40s %-26s %-12s %s\n", c.metric.c_str(), cell.c_str(),
                    expected.c_str(), Num(got).c_str(), ok ? "ok" : "FAIL");
      table += row;
      json r = {{"metric", c.metric}, {"cell", cell}, {"expected", expected},
                {"got", got},         {"passed", ok}, {"line", c.line}};
      if (c.has_min) r["min"] = c.min;
      if (c.has_max) r["max"] = c.max;
      if (c.baseline) r["baseline"] = base;
      results.push_back(r);
    }
  }
  out << table;
  const int total = static_cast<int>(results.size());
  out << (failed == 0 ? "check passed: " : "check FAILED: ") << total - failed << "/" << total
      << " expectations hold\n";
  const json report = {{"target", o.target},
                       {"expectations", o.expect},
                       {"passed", failed == 0},
                       {"checks", results},
                       {"metrics", metrics}};
  io::WriteFileAtomic((dir / "check.json").string(), report.dump(2) + "\n");
  if (!o.junit.empty()) {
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
  return failed == 0 ? 0 : 1;
}

}  // namespace silbench::experiments
