#include "silbench/experiments/experiment.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/experiments/scene/scene_loader.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxCells = 100000;

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, int line, const std::string& msg) const {
    throw InputError(file_, key, line, msg);
  }

  long long Integer(const YAML::Node& n, const std::string& key, long long lo, long long hi) const {
    if (!n.IsScalar()) Fail(key, LineOf(n), "expected an integer");
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      Fail(key, LineOf(n), "expected an integer, got '" + n.Scalar() + "'");
    }
    if (v < lo || v > hi) {
      Fail(key, LineOf(n),
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               std::to_string(v));
    }
    return v;
  }

  std::string String(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(key, LineOf(n), "expected a string");
    return n.Scalar();
  }

  // A value for a scene key: a scalar, or a flow list of scalars (for vector keys); never
  // non-finite. Returned as YAML text for the scene loader.
  std::string Value(const YAML::Node& n, const std::string& key, bool allow_list) const {
    if (n.IsScalar()) {
      CheckFinite(n, key);
      return n.Scalar();
    }
    if (allow_list && n.IsSequence()) {
      std::string out = "[";
      for (std::size_t i = 0; i < n.size(); ++i) {
        if (!n[i].IsScalar()) Fail(key, LineOf(n[i]), "expected a list of numbers");
        CheckFinite(n[i], key);
        out += (i ? ", " : "") + n[i].Scalar();
      }
      return out + "]";
    }
    Fail(key, LineOf(n),
         allow_list ? "expected a value (a number, a word or a list of numbers)"
                    : "expected a single value (a number or a word)");
  }

  void CheckFinite(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      return;  // not a number (a word, a boolean): the scene decides
    }
    if (!std::isfinite(v))
      Fail(key, LineOf(n), "must be a finite number, got '" + n.Scalar() + "'");
  }

  // A scene key given as a map key: dotted, no empty segment, not one the experiment owns.
  std::string SceneKey(const YAML::Node& k, const std::string& section) const {
    const std::string key = k.as<std::string>();
    const std::string where = section + "." + key;
    if (key.empty() || key.front() == '.' || key.back() == '.' ||
        key.find("..") != std::string::npos) {
      Fail(where, LineOf(k), "expected a dotted scene key, e.g. belt.speed");
    }
    if (key == "seed" || key == "targets.count") {
      Fail(where, LineOf(k),
           "set by the experiment itself (its `" + std::string(key == "seed" ? "seed" : "targets") +
               ":` key and the cell key)");
    }
    return key;
  }

 private:
  std::string file_;
};

bool SameValue(const std::string& a, const std::string& b) {
  if (a == b) return true;
  try {
    std::size_t ia = 0, ib = 0;
    const double x = std::stod(a, &ia), y = std::stod(b, &ib);
    return ia == a.size() && ib == b.size() && x == y;
  } catch (const std::exception&) {
    return false;
  }
}

std::string Slugify(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == '=' || c == '+';
    out += ok ? c : '_';
  }
  return out;
}

std::string Hex8(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%08llx", static_cast<unsigned long long>(v & 0xffffffffULL));
  return buf;
}

}  // namespace

std::uint64_t Fnv1a64(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::vector<ReferenceRow> ReadReferenceTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the reference table");
  std::vector<ReferenceRow> rows;
  std::map<std::string, std::size_t> column;
  std::string line;
  int n = 0;
  static const char* kColumns[] = {"d_cm",      "v_mps",  "triggered", "total",
                                   "ptrig_pct", "err_cm", "t_ms"};
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (column.empty()) {
      for (std::size_t i = 0; i < fields.size(); ++i) column[fields[i]] = i;
      for (const char* c : kColumns) {
        if (!column.count(c)) throw InputError(path, c, n, "the header lacks this column");
      }
      continue;
    }
    double v[7];
    for (int i = 0; i < 7; ++i) {
      const std::size_t at = column[kColumns[i]];
      if (at >= fields.size()) throw InputError(path, kColumns[i], n, "missing value");
      try {
        std::size_t used = 0;
        v[i] = std::stod(fields[at], &used);
        if (used != fields[at].size() || !std::isfinite(v[i])) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw InputError(path, kColumns[i], n,
                         "expected a finite number, got '" + fields[at] + "'");
      }
    }
    rows.push_back({v[0], v[1], static_cast<int>(v[2]), static_cast<int>(v[3]), v[4], v[5], v[6]});
  }
  if (rows.empty()) throw InputError(path, "", n, "the reference table has no rows");
  return rows;
}

Experiment LoadExperiment(const std::string& path) {
  Experiment e;
  e.path = path;
  const Reader r(path);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", 0, "cannot open the experiment file");
    std::ostringstream ss;
    ss << in.rdbuf();
    e.text = ss.str();
  }
  YAML::Node root;
  try {
    root = YAML::Load(e.text);
  } catch (const YAML::ParserException& ex) {
    r.Fail("", ex.mark.line + 1, "not valid YAML: " + ex.msg);
  }
  if (!root || root.IsNull()) r.Fail("", 0, "the experiment file is empty");
  if (!root.IsMap()) r.Fail("", 1, "an experiment file must be a map of keys");

  static const std::set<std::string> kAllowed = {"name",    "description",   "scene",    "seed",
                                                 "targets", "quick_targets", "repeats",  "set",
                                                 "grid",    "cells",         "reference"};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!kAllowed.count(key)) {
      r.Fail(key, LineOf(kv.first),
             "unknown key; allowed here: name, description, scene, seed, targets, "
             "quick_targets, repeats, set, grid, cells, reference");
    }
  }
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };

  e.name = root["name"] ? r.String(root["name"], "name") : fs::path(path).stem().string();
  if (root["description"]) e.description = r.String(root["description"], "description");
  if (!root["scene"])
    r.Fail("scene", 0, "missing: the scene file to sweep, e.g. scene: ../scenes/tube_bench.yaml");
  e.scene_path = resolve(r.String(root["scene"], "scene"));
  if (!fs::is_regular_file(e.scene_path)) {
    r.Fail("scene", LineOf(root["scene"]), "no such scene file: " + e.scene_path);
  }
  if (root["seed"]) {
    e.seed = static_cast<std::uint64_t>(r.Integer(root["seed"], "seed", 0, (1LL << 62)));
  }
  if (root["targets"])
    e.targets = static_cast<int>(r.Integer(root["targets"], "targets", 1, 100000));
  e.quick_targets = std::min(e.quick_targets, e.targets);
  if (root["quick_targets"]) {
    e.quick_targets =
        static_cast<int>(r.Integer(root["quick_targets"], "quick_targets", 1, e.targets));
  }
  if (root["repeats"]) e.repeats = static_cast<int>(r.Integer(root["repeats"], "repeats", 1, 1000));
  if (root["reference"]) {
    e.reference_path = resolve(r.String(root["reference"], "reference"));
    if (!fs::is_regular_file(e.reference_path)) {
      r.Fail("reference", LineOf(root["reference"]), "no such file: " + e.reference_path);
    }
    e.reference = ReadReferenceTable(e.reference_path);
  }

  std::set<std::string> fixed_keys;
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) r.Fail("set", LineOf(set), "expected a map of scene keys to values");
    for (const auto& kv : set) {
      const std::string key = r.SceneKey(kv.first, "set");
      e.fixed.push_back({key, r.Value(kv.second, "set." + key, true), LineOf(kv.first)});
      fixed_keys.insert(key);
    }
  }

  // The swept points: a grid (cartesian product, first key slowest) or a list of cells.
  std::vector<std::vector<ExperimentParam>> points;
  const YAML::Node grid = root["grid"], cells = root["cells"];
  if (grid && cells) r.Fail("cells", LineOf(cells), "give either grid or cells, not both");
  if (!grid && !cells) {
    r.Fail("grid", 0, "missing: a grid of values to sweep, e.g. grid: {belt.speed: [0.3, 0.5]}");
  }
  if (grid) {
    if (!grid.IsMap()) r.Fail("grid", LineOf(grid), "expected a map of scene keys to value lists");
    if (grid.size() == 0) r.Fail("grid", LineOf(grid), "the grid is empty: give at least one key");
    points.emplace_back();
    for (const auto& kv : grid) {
      const std::string key = r.SceneKey(kv.first, "grid");
      const std::string where = "grid." + key;
      if (fixed_keys.count(key)) r.Fail(where, LineOf(kv.first), "also given under set");
      const YAML::Node values = kv.second;
      if (!values.IsSequence()) r.Fail(where, LineOf(values), "expected a list of values");
      if (values.size() == 0) r.Fail(where, LineOf(values), "empty list: give at least one value");
      std::vector<ExperimentParam> axis;
      for (const YAML::Node& v : values) {
        const std::string text = r.Value(v, where, false);
        for (const ExperimentParam& p : axis) {
          if (SameValue(p.value, text)) r.Fail(where, LineOf(v), "value " + text + " given twice");
        }
        axis.push_back({key, text, LineOf(v)});
      }
      std::vector<std::vector<ExperimentParam>> next;
      for (const auto& pt : points) {
        for (const ExperimentParam& p : axis) {
          next.push_back(pt);
          next.back().push_back(p);
        }
      }
      points = std::move(next);
      e.grid_keys.push_back(key);
      if (points.size() > static_cast<std::size_t>(kMaxCells)) {
        r.Fail("grid", LineOf(grid), "more than " + std::to_string(kMaxCells) + " cells");
      }
    }
  } else {
    if (!cells.IsSequence() || cells.size() == 0) {
      r.Fail("cells", LineOf(cells), "expected a non-empty list of maps of scene keys to values");
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const YAML::Node c = cells[i];
      const std::string where = "cells[" + std::to_string(i) + "]";
      if (!c.IsMap() || c.size() == 0)
        r.Fail(where, LineOf(c), "expected a map of scene keys to values");
      std::vector<ExperimentParam> pt;
      std::vector<std::string> keys;
      for (const auto& kv : c) {
        const std::string key = r.SceneKey(kv.first, where);
        if (fixed_keys.count(key))
          r.Fail(where + "." + key, LineOf(kv.first), "also given under set");
        pt.push_back({key, r.Value(kv.second, where + "." + key, false), LineOf(kv.second)});
        keys.push_back(key);
      }
      if (i == 0) {
        e.grid_keys = keys;
      } else if (keys != e.grid_keys) {
        r.Fail(where, LineOf(c),
               "every cell must set the same keys, in the same order, as cells[0]");
      }
      for (const auto& other : points) {
        bool same = true;
        for (std::size_t j = 0; j < pt.size(); ++j) same &= SameValue(other[j].value, pt[j].value);
        if (same) r.Fail(where, LineOf(c), "the same cell is listed twice");
      }
      points.push_back(pt);
    }
    if (points.size() > static_cast<std::size_t>(kMaxCells)) {
      r.Fail("cells", LineOf(cells), "more than " + std::to_string(kMaxCells) + " cells");
    }
  }
  if (points.size() * static_cast<std::size_t>(e.repeats) > static_cast<std::size_t>(kMaxCells)) {
    r.Fail("repeats", LineOf(root["repeats"]), "more than " + std::to_string(kMaxCells) + " cells");
  }

  std::set<std::string> slugs;
  for (const auto& pt : points) {
    for (int rep = 0; rep < e.repeats; ++rep) {
      ExperimentCell cell;
      cell.index = static_cast<int>(e.cells.size());
      cell.params = pt;
      cell.repeat = rep;
      std::string slug;
      for (const ExperimentParam& p : pt) {
        cell.key += p.key + "=" + p.value + " ";
        slug += (slug.empty() ? "" : "__") + Slugify(p.key + "=" + p.value);
      }
      cell.key += "repeat=" + std::to_string(rep);
      if (e.repeats > 1) slug += "__r" + std::to_string(rep);
      if (slug.size() > 120 || slugs.count(slug))
        slug = slug.substr(0, 100) + "-" + Hex8(Fnv1a64(cell.key));
      slugs.insert(slug);
      cell.slug = slug;
      cell.seed = StreamSeed(e.seed, Fnv1a64(cell.key));
      e.cells.push_back(cell);
    }
  }
  // Every value must be valid for the scene before anything runs.
  for (const ExperimentCell& cell : e.cells) (void)ConfigForCell(e, cell, false);
  return e;
}

TubeBenchConfig ConfigForCell(const Experiment& e, const ExperimentCell& cell, bool quick) {
  SceneLoadOptions load;
  std::vector<const ExperimentParam*> given;
  for (const ExperimentParam& p : e.fixed) given.push_back(&p);
  for (const ExperimentParam& p : cell.params) given.push_back(&p);
  for (const ExperimentParam* p : given) load.overrides.push_back(p->key + "=" + p->value);
  load.overrides.push_back("targets.count=" + std::to_string(quick ? e.quick_targets : e.targets));
  load.seed = cell.seed;
  TubeBenchConfig config;
  try {
    config = LoadScene(e.scene_path, load);
  } catch (const InputError& ex) {
    if (ex.file().rfind("--set ", 0) != 0) throw;  // an error in the scene file itself
    // Report it where the experiment gave the value.
    const ExperimentParam* source = nullptr;
    for (const ExperimentParam* p : given) {
      if (ex.key() == p->key || ex.key().rfind(p->key + ".", 0) == 0 ||
          p->key.rfind(ex.key() + ".", 0) == 0) {
        source = p;
      }
    }
    if (!source) throw InputError(e.path, "targets", 0, ex.message());
    throw InputError(e.path, source->key, source->line,
                     ex.message() + " (scene " + e.scene_path + ", cell " + cell.key + ")");
  }
  if (!config.rig.world.targets.list.empty()) {
    throw InputError(e.path, "scene", 0,
                     "the scene lists its targets (targets.list); a sweep needs a counted scene");
  }
  return config;
}

}  // namespace silbench::experiments
