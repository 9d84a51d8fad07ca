#include "check/expectations.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "scene/yaml_reader.h"
#include "silbench/bench/loop/trigger_scoring.h"
#include "silbench/bench/scene/scene_loader.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

// One entry of checks:.
Check ReadCheck(bench::YamlReader& r, const YAML::Node& c, const std::string& k, CheckTarget kind,
                const Expectations& x) {
  r.ExpectMap(c, k, {"metric", "cell", "min", "max", "baseline", "relative", "absolute"});
  Check ch;
  ch.line = bench::YamlReader::LineOf(c);
  ch.relative = x.relative;
  ch.absolute = x.absolute;
  if (!c["metric"]) r.Fail(k + ".metric", ch.line, "every check names a metric");
  ch.metric = r.As<std::string>(c["metric"], k + ".metric", "a metric name");
  const std::vector<std::string>& metrics =
      kind == CheckTarget::kLitchi ? kPickingMetrics : kRunMetrics;
  const bool known =
      std::count(metrics.begin(), metrics.end(), ch.metric) > 0 ||
      (kind == CheckTarget::kLitchi &&
       (std::count(kPickingOverall.begin(), kPickingOverall.end(), ch.metric) ||
        std::count(kPrepositionMetrics.begin(), kPrepositionMetrics.end(), ch.metric) ||
        std::count(kFruitTrackMetrics.begin(), kFruitTrackMetrics.end(), ch.metric)));
  if (!known) {
    std::string list;
    for (const std::string& m : metrics) list += (list.empty() ? "" : ", ") + m;
    if (kind == CheckTarget::kLitchi) {
      for (const std::string& m : kPickingOverall) list += ", " + m;
      list += " (those in cell overall); for an orchard scene, in cell preposition:";
      for (const std::string& m : kPrepositionMetrics) list += " " + m;
      list += "; in cell fruit_track:";
      for (const std::string& m : kFruitTrackMetrics) list += " " + m;
    }
    r.Fail(k + ".metric", bench::YamlReader::LineOf(c["metric"]),
           "unknown metric '" + ch.metric + "' for this target; known: " + list);
  }
  if (c["cell"]) ch.cell = r.As<std::string>(c["cell"], k + ".cell", "a cell name");
  if (c["min"]) {
    ch.has_min = true;
    ch.min = r.As<double>(c["min"], k + ".min", "a number");
  }
  if (c["max"]) {
    ch.has_max = true;
    ch.max = r.As<double>(c["max"], k + ".max", "a number");
  }
  if (c["baseline"]) ch.baseline = r.As<bool>(c["baseline"], k + ".baseline", "true or false");
  if (c["relative"]) ch.relative = r.As<double>(c["relative"], k + ".relative", "a number");
  if (c["absolute"]) ch.absolute = r.As<double>(c["absolute"], k + ".absolute", "a number");
  for (double v : {ch.min, ch.max, ch.relative, ch.absolute}) {
    if (!std::isfinite(v)) r.Fail(k, ch.line, "numbers must be finite");
  }
  if (!ch.has_min && !ch.has_max && !ch.baseline) {
    r.Fail(k, ch.line, "a check needs min, max or baseline: true");
  }
  if (ch.has_min && ch.has_max && ch.min > ch.max) {
    r.Fail(k + ".max", bench::YamlReader::LineOf(c["max"]), "max is below min");
  }
  if (ch.relative < 0.0 || ch.absolute < 0.0) r.Fail(k, ch.line, "tolerances must be >= 0");
  if (ch.baseline && x.baseline.empty()) {
    r.Fail(k + ".baseline", bench::YamlReader::LineOf(c["baseline"]),
           "a baseline check needs the file's baseline: key");
  }
  return ch;
}

// The keys that apply to the target as a whole.
void ReadTargetKeys(bench::YamlReader& r, const YAML::Node& root, CheckTarget kind,
                    Expectations* x) {
  if (root["targets"]) {
    x->targets = static_cast<int>(r.IntegerIn(root["targets"], "targets", 1, 100000));
  }
  if (root["clusters"]) {
    x->clusters = static_cast<int>(r.IntegerIn(root["clusters"], "clusters", 1, 100000));
  }
  if (root["views"]) {
    x->views = static_cast<int>(r.IntegerIn(root["views"], "views", 1, 10000));
  }
  if (root["sequences"]) {
    x->sequences = static_cast<int>(r.IntegerIn(root["sequences"], "sequences", 1, 1000));
  }
  if (root["quick"]) x->quick = r.As<bool>(root["quick"], "quick", "true or false");
  const auto only_for = [&](const char* key, bool ok, const char* what) {
    if (root[key] && !ok) {
      r.Fail(key, bench::YamlReader::LineOf(root[key]), std::string("applies only to ") + what);
    }
  };
  only_for("targets", kind == CheckTarget::kTube, "a tube scene (an experiment sets its own)");
  only_for("clusters", kind == CheckTarget::kLitchi, "a litchi scene");
  only_for("views", kind == CheckTarget::kLitchi, "a litchi orchard scene");
  only_for("sequences", kind == CheckTarget::kLitchi, "a litchi orchard scene");
  only_for("quick", kind == CheckTarget::kExperiment, "an experiment");
  only_for("set", kind != CheckTarget::kExperiment, "scenes (an experiment has its own set:)");
  if (const YAML::Node s = root["set"]) {
    if (!s.IsSequence())
      r.Fail("set", bench::YamlReader::LineOf(s), "expected a list of key=value");
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::string key = "set[" + std::to_string(i) + "]";
      const std::string entry = r.As<std::string>(s[i], key, "key=value");
      if (entry.find('=') == std::string::npos || entry.front() == '=') {
        r.Fail(key, bench::YamlReader::LineOf(s[i]), "expected key=value, got '" + entry + "'");
      }
      x->set.push_back(entry);
      x->set_lines.push_back(bench::YamlReader::LineOf(s[i]));
    }
  }
  if (root["baseline"]) {
    const std::string b = r.As<std::string>(root["baseline"], "baseline", "a file name");
    x->baseline = (fs::path(x->path).parent_path() / b).lexically_normal().string();
  }
  if (const YAML::Node t = root["tolerance"]) {
    r.ExpectMap(t, "tolerance", {"relative", "absolute"});
    if (t["relative"]) {
      x->relative = r.As<double>(t["relative"], "tolerance.relative", "a number");
    }
    if (t["absolute"]) {
      x->absolute = r.As<double>(t["absolute"], "tolerance.absolute", "a number");
    }
    if (!(x->relative >= 0.0) || !(x->absolute >= 0.0)) {
      r.Fail("tolerance", bench::YamlReader::LineOf(t), "tolerances must be >= 0");
    }
  }
}

}  // namespace

// summary.json's names: the trigger scores, then the tracker's.
const std::vector<std::string> kRunMetrics = [] {
  std::vector<std::string> names;
  const bench::RunSummary none;
  bench::VisitTriggerSummary(none, [&names](const char* name, auto) { names.push_back(name); });
  for (const auto& [name, value] : bench::TrackingSummaryValues(none)) names.push_back(name);
  return names;
}();
const std::vector<std::string> kPickingMetrics = {
    "found_rate",       "stereo_matched_rate", "success_r1",      "success_r2",
    "picked_first_cut", "picked_two_cuts",     "err_px_mean",     "err_px_median",
    "err_px_p90",       "err_px_max",          "err_m_mean",      "err_m_median",
    "err_m_p90",        "err_m_max",           "err_m_std",       "rel_err_mean",
    "rel_err_max",      "rgbd_found_rate",     "rgbd_err_m_mean", "rgbd_err_m_median",
    "rgbd_err_m_p90",   "rgbd_err_m_max",      "type_accuracy"};
const std::vector<std::string> kPrepositionMetrics = {
    "clusters", "detected_rate", "paired_rate", "mismatched_pairs", "fragment_pairs", "false_pairs",
    "scored", "abs_err_m_max", "abs_err_m_mean", "abs_err_m_std", "abs_err_m_median",
    "abs_err_m_p90", "rel_err_mean", "rel_err_max", "err_3d_m_mean", "err_3d_m_p90",
    // with preposition.rgbd: the RGB-D fruit localisation over the trees
    "fruit_located_rate", "fruit_located_rate_visible", "fruit_false_per_cluster",
    "fruit_err_m_mean", "fruit_err_m_median", "fruit_err_m_p90", "fruit_err_m_max"};
// FruitTrackMetrics without the per-threshold ones.
const std::vector<std::string> kFruitTrackMetrics = {"mota",
                                                     "idf1",
                                                     "hota",
                                                     "motp",
                                                     "idsw",
                                                     "mt_fraction",
                                                     "ml_fraction",
                                                     "ripe_mota",
                                                     "ripe_motp",
                                                     "ripe_mt_fraction",
                                                     "ripe_ml_fraction",
                                                     "ripe_fruits",
                                                     "half_mature_mota",
                                                     "half_mature_motp",
                                                     "half_mature_mt_fraction",
                                                     "half_mature_ml_fraction",
                                                     "half_mature_fruits"};
const std::vector<std::string> kPickingOverall = {"settled",
                                                  "type_b_fraction",
                                                  "fruit_located_rate",
                                                  "fruit_located_rate_visible",
                                                  "fruit_false_per_cluster",
                                                  "fruit_err_m_mean",
                                                  "fruit_err_m_median",
                                                  "fruit_err_m_p90",
                                                  "fruit_err_m_max"};
const std::set<std::string> kSummed = {"triggered",   "total",  "measured",       "false_triggers",
                                       "id_switches", "frames", "frames_dropped", "mot_idsw"};

CheckTarget CheckTargetOf(const std::string& path) {
  const YAML::Node root = bench::ParseYamlFile(path, "file");
  if (root.IsMap() && (root["grid"] || root["cells"])) return CheckTarget::kExperiment;
  return bench::SceneBench(path) == bench::Bench::kLitchi ? CheckTarget::kLitchi
                                                          : CheckTarget::kTube;
}

Expectations LoadExpectations(const std::string& path, CheckTarget kind) {
  const YAML::Node root = bench::ParseYamlFile(path, "expectations file");
  bench::YamlReader r(path);
  Expectations x;
  x.path = path;
  r.ExpectMap(root, "",
              {"targets", "clusters", "views", "sequences", "quick", "set", "baseline", "tolerance",
               "checks"});
  ReadTargetKeys(r, root, kind, &x);
  const YAML::Node checks = root["checks"];
  if (!checks || !checks.IsSequence() || checks.size() == 0) {
    r.Fail("checks", checks ? bench::YamlReader::LineOf(checks) : 0,
           "expected a non-empty list of checks ({metric: ..., min/max/baseline})");
  }
  for (std::size_t i = 0; i < checks.size(); ++i) {
    x.checks.push_back(ReadCheck(r, checks[i], "checks[" + std::to_string(i) + "]", kind, x));
  }
  return x;
}

}  // namespace silbench::experiments
