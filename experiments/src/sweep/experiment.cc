#include "silbench/experiments/sweep/experiment.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "scene/yaml_reader.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/core/parse.h"
#include "silbench/core/random.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxCells = 100000;

// A value for a scene key: a scalar, or a flow list of scalars (for vector keys); never
// non-finite. Returned as YAML text for the scene loader.
void CheckFinite(const bench::YamlReader& r, const YAML::Node& n, const std::string& key) {
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    return;  // not a number (a word, a boolean): the scene decides
  }
  if (!std::isfinite(v)) {
    r.Fail(key, bench::YamlReader::LineOf(n), "must be a finite number, got '" + n.Scalar() + "'");
  }
}

std::string SceneValue(const bench::YamlReader& r, const YAML::Node& n, const std::string& key,
                       bool allow_list) {
  if (n.IsScalar()) {
    CheckFinite(r, n, key);
    return n.Scalar();
  }
  if (allow_list && n.IsSequence()) {
    std::string out = "[";
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar())
        r.Fail(key, bench::YamlReader::LineOf(n[i]), "expected a list of numbers");
      CheckFinite(r, n[i], key);
      out += (i ? ", " : "") + n[i].Scalar();
    }
    return out + "]";
  }
  r.Fail(key, bench::YamlReader::LineOf(n),
         allow_list ? "expected a value (a number, a word or a list of numbers)"
                    : "expected a single value (a number or a word)");
}

// A scene key given as a map key: dotted, no empty segment, not one the experiment owns.
std::string SceneKey(const bench::YamlReader& r, const YAML::Node& k, const std::string& section) {
  const std::string key = k.as<std::string>();
  const std::string where = section + "." + key;
  const int line = bench::YamlReader::LineOf(k);
  if (key.empty() || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string::npos) {
    r.Fail(where, line, "expected a dotted scene key, e.g. belt.speed");
  }
  if (key == "seed" || key == "targets.count") {
    r.Fail(where, line,
           "set by the experiment itself (its `" + std::string(key == "seed" ? "seed" : "targets") +
               ":` key and the cell key)");
  }
  return key;
}

// A value's identity (0.3 and 0.30 are the same value): a number by its double, anything else
// by its text.
std::string CanonicalValue(const std::string& a) {
  if (const std::optional<double> x = ParseDouble(a)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "#%.17g", *x);
    return buf;
  }
  return "$" + a;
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
      const std::optional<double> x = ParseDouble(fields[at]);
      if (!x || !std::isfinite(*x)) {
        throw InputError(path, kColumns[i], n,
                         "expected a finite number, got '" + fields[at] + "'");
      }
      v[i] = *x;
    }
    rows.push_back({v[0], v[1], static_cast<int>(v[2]), static_cast<int>(v[3]), v[4], v[5], v[6]});
  }
  if (rows.empty()) throw InputError(path, "", n, "the reference table has no rows");
  return rows;
}

namespace {

using Point = std::vector<ExperimentParam>;

// The keys about the experiment itself: name, scene, seed, sizes, reference table.
void ReadHeader(const bench::YamlReader& r, const YAML::Node& root, Experiment* e) {
  const std::string& path = e->path;
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };
  e->name = root["name"] ? r.As<std::string>(root["name"], "name", "a string")
                         : fs::path(path).stem().string();
  if (root["description"]) {
    e->description = r.As<std::string>(root["description"], "description", "a string");
  }
  if (!root["scene"])
    r.Fail("scene", 0, "missing: the scene file to sweep, e.g. scene: ../scenes/tube_bench.yaml");
  e->scene_path = resolve(r.As<std::string>(root["scene"], "scene", "a string"));
  if (!fs::is_regular_file(e->scene_path)) {
    r.Fail("scene", bench::YamlReader::LineOf(root["scene"]),
           "no such scene file: " + e->scene_path);
  }
  if (bench::SceneBench(e->scene_path) == bench::Bench::kLitchi) {
    r.Fail("scene", bench::YamlReader::LineOf(root["scene"]),
           e->scene_path +
               " is a litchi picking scene (bench: litchi); experiments sweep the tube bench. "
               "Run the litchi bench with silbench picking, or check it with silbench check");
  }
  if (root["seed"]) {
    e->seed = static_cast<std::uint64_t>(r.IntegerIn(root["seed"], "seed", 0, (1LL << 62)));
  }
  if (root["targets"])
    e->targets = static_cast<int>(r.IntegerIn(root["targets"], "targets", 1, 100000));
  e->quick_targets = std::min(e->quick_targets, e->targets);
  if (root["quick_targets"]) {
    e->quick_targets =
        static_cast<int>(r.IntegerIn(root["quick_targets"], "quick_targets", 1, e->targets));
  }
  if (root["repeats"])
    e->repeats = static_cast<int>(r.IntegerIn(root["repeats"], "repeats", 1, 1000));
  if (root["reference"]) {
    e->reference_path = resolve(r.As<std::string>(root["reference"], "reference", "a string"));
    if (!fs::is_regular_file(e->reference_path)) {
      r.Fail("reference", bench::YamlReader::LineOf(root["reference"]),
             "no such file: " + e->reference_path);
    }
    e->reference = ReadReferenceTable(e->reference_path);
  }
}

// The grid: the cartesian product of its value lists, the first key slowest.
std::vector<Point> ReadGrid(const bench::YamlReader& r, const YAML::Node& grid,
                            const std::set<std::string>& fixed_keys, Experiment* e) {
  const int grid_line = bench::YamlReader::LineOf(grid);
  if (!grid.IsMap()) r.Fail("grid", grid_line, "expected a map of scene keys to value lists");
  if (grid.size() == 0) r.Fail("grid", grid_line, "the grid is empty: give at least one key");
  std::vector<Point> points(1);
  for (const auto& kv : grid) {
    const std::string key = SceneKey(r, kv.first, "grid");
    const std::string where = "grid." + key;
    if (fixed_keys.count(key))
      r.Fail(where, bench::YamlReader::LineOf(kv.first), "also given under set");
    const YAML::Node values = kv.second;
    const int line = bench::YamlReader::LineOf(values);
    if (!values.IsSequence()) r.Fail(where, line, "expected a list of values");
    if (values.size() == 0) r.Fail(where, line, "empty list: give at least one value");
    // The product is checked before it is made.
    if (values.size() > static_cast<std::size_t>(kMaxCells) / points.size()) {
      r.Fail("grid", grid_line,
             "more than " + std::to_string(kMaxCells) + " cells (" + std::to_string(points.size()) +
                 " x " + std::to_string(values.size()) + " up to " + where + ")");
    }
    Point axis;
    std::set<std::string> seen;
    for (const YAML::Node& v : values) {
      const std::string text = SceneValue(r, v, where, false);
      if (!seen.insert(CanonicalValue(text)).second) {
        r.Fail(where, bench::YamlReader::LineOf(v), "value " + text + " given twice");
      }
      axis.push_back({key, text, bench::YamlReader::LineOf(v), {}});
    }
    std::vector<Point> next;
    for (const Point& pt : points) {
      for (const ExperimentParam& p : axis) {
        next.push_back(pt);
        next.back().push_back(p);
      }
    }
    points = std::move(next);
    e->grid_keys.push_back(key);
  }
  return points;
}

// An explicit list of cells, each setting the same keys.
std::vector<Point> ReadCellList(const bench::YamlReader& r, const YAML::Node& cells,
                                const std::set<std::string>& fixed_keys, Experiment* e) {
  if (!cells.IsSequence() || cells.size() == 0) {
    r.Fail("cells", bench::YamlReader::LineOf(cells),
           "expected a non-empty list of maps of scene keys to values");
  }
  if (cells.size() > static_cast<std::size_t>(kMaxCells)) {
    r.Fail("cells", bench::YamlReader::LineOf(cells),
           "more than " + std::to_string(kMaxCells) + " cells");
  }
  std::vector<Point> points;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const YAML::Node c = cells[i];
    const std::string where = "cells[" + std::to_string(i) + "]";
    const int line = bench::YamlReader::LineOf(c);
    if (!c.IsMap() || c.size() == 0) r.Fail(where, line, "expected a map of scene keys to values");
    Point pt;
    std::vector<std::string> keys;
    for (const auto& kv : c) {
      const std::string key = SceneKey(r, kv.first, where);
      if (fixed_keys.count(key)) {
        r.Fail(where + "." + key, bench::YamlReader::LineOf(kv.first), "also given under set");
      }
      pt.push_back({key,
                    SceneValue(r, kv.second, where + "." + key, false),
                    bench::YamlReader::LineOf(kv.second),
                    {}});
      keys.push_back(key);
    }
    if (i == 0) {
      e->grid_keys = keys;
    } else if (keys != e->grid_keys) {
      r.Fail(where, line, "every cell must set the same keys, in the same order, as cells[0]");
    }
    std::string identity;
    for (const ExperimentParam& p : pt) identity += CanonicalValue(p.value) + '\n';
    if (!seen.insert(identity).second) r.Fail(where, line, "the same cell is listed twice");
    points.push_back(pt);
  }
  return points;
}

// `variants:` a map of names to maps of scene overrides ({} for none; {set_file: FILE} for a set
// file's, e.g. a calibrated.yaml); the points of the grid, crossed with them (the variant first,
// slowest).
std::vector<Point> ReadVariants(const bench::YamlReader& r, const YAML::Node& variants,
                                const std::set<std::string>& fixed_keys,
                                const std::vector<Point>& points, Experiment* e) {
  const int line = bench::YamlReader::LineOf(variants);
  if (!variants.IsMap() || variants.size() == 0) {
    r.Fail("variants", line,
           "expected a map of names to maps of scene overrides, e.g. "
           "variants: {all: {}, no_blur: {camera.motion_blur: false}}");
  }
  if (std::find(e->grid_keys.begin(), e->grid_keys.end(), kVariantKey) != e->grid_keys.end()) {
    r.Fail("variants", line, "a grid key is already called 'variant'");
  }
  for (const auto& kv : variants) {
    ExperimentVariant v;
    v.name = r.As<std::string>(kv.first, "variants", "a variant name");
    v.line = bench::YamlReader::LineOf(kv.first);
    const std::string where = "variants." + v.name;
    if (v.name.empty() || v.name.find_first_of(" =/") != std::string::npos) {
      r.Fail(where, v.line, "a variant name is a word without spaces, '=' or '/'");
    }
    for (const ExperimentVariant& other : e->variants) {
      if (other.name == v.name) r.Fail(where, v.line, "variant given twice");
    }
    if (!kv.second.IsMap() && !kv.second.IsNull()) {
      r.Fail(where, bench::YamlReader::LineOf(kv.second), "expected a map of scene keys to values");
    }
    if (kv.second.IsMap() && kv.second.size() == 1 && kv.second["set_file"]) {
      // {set_file: FILE}: the overrides of a set file (a calibrated.yaml), resolved against the
      // experiment file's folder.
      const YAML::Node f = kv.second["set_file"];
      const std::string given = r.As<std::string>(f, where + ".set_file", "a file name");
      const fs::path dir = fs::path(e->path).parent_path();
      const std::string file =
          fs::path(given).is_absolute() ? given : (dir / given).lexically_normal().string();
      if (!fs::is_regular_file(file)) {
        r.Fail(where + ".set_file", bench::YamlReader::LineOf(f), "no such set file: " + file);
      }
      for (const bench::SetFileEntry& o : bench::ReadSetFile(file)) {
        if (fixed_keys.count(o.key) ||
            std::find(e->grid_keys.begin(), e->grid_keys.end(), o.key) != e->grid_keys.end()) {
          r.Fail(where + ".set_file", bench::YamlReader::LineOf(f),
                 file + " sets " + o.key + ", also given under set or grid");
        }
        v.overrides.push_back({o.key, o.value, o.line, file});
      }
    } else if (kv.second.IsMap()) {
      for (const auto& o : kv.second) {
        const std::string key = SceneKey(r, o.first, where);
        if (fixed_keys.count(key) ||
            std::find(e->grid_keys.begin(), e->grid_keys.end(), key) != e->grid_keys.end()) {
          r.Fail(where + "." + key, bench::YamlReader::LineOf(o.first),
                 "also given under set or grid: a variant may not override it");
        }
        v.overrides.push_back({key,
                               SceneValue(r, o.second, where + "." + key, true),
                               bench::YamlReader::LineOf(o.first),
                               {}});
      }
    }
    e->variants.push_back(std::move(v));
  }
  if (e->variants.size() > static_cast<std::size_t>(kMaxCells) / points.size()) {
    r.Fail("variants", line,
           "more than " + std::to_string(kMaxCells) + " cells (" + std::to_string(points.size()) +
               " points x " + std::to_string(e->variants.size()) + " variants)");
  }
  std::vector<Point> crossed;
  for (const ExperimentVariant& v : e->variants) {
    for (const Point& pt : points) {
      crossed.push_back({{kVariantKey, v.name, v.line, {}}});
      crossed.back().insert(crossed.back().end(), pt.begin(), pt.end());
    }
  }
  e->grid_keys.insert(e->grid_keys.begin(), kVariantKey);
  e->paired.push_back(kVariantKey);
  return crossed;
}

// Each point times each repeat: its key, folder name and seed.
void MakeCells(const std::vector<Point>& points, Experiment* e) {
  std::set<std::string> slugs;
  for (const Point& pt : points) {
    for (int rep = 0; rep < e->repeats; ++rep) {
      ExperimentCell cell;
      cell.index = static_cast<int>(e->cells.size());
      cell.params = pt;
      cell.repeat = rep;
      std::string slug;
      for (const ExperimentParam& p : pt) {
        cell.key += p.key + "=" + p.value + " ";
        slug += (slug.empty() ? "" : "__") + Slugify(p.key + "=" + p.value);
      }
      cell.key += "repeat=" + std::to_string(rep);
      std::string seed_key;
      for (const ExperimentParam& p : pt) {
        if (std::find(e->paired.begin(), e->paired.end(), p.key) == e->paired.end()) {
          seed_key += p.key + "=" + p.value + " ";
        }
      }
      seed_key += "repeat=" + std::to_string(rep);
      if (e->repeats > 1) slug += "__r" + std::to_string(rep);
      if (slug.size() > 120 || slugs.count(slug))
        slug = slug.substr(0, 100) + "-" + Hex8(Fnv1a64(cell.key));
      slugs.insert(slug);
      cell.slug = slug;
      cell.seed = StreamSeed(e->seed, Fnv1a64(seed_key));
      e->cells.push_back(cell);
    }
  }
}

}  // namespace

Experiment LoadExperiment(const std::string& path) {
  Experiment e;
  e.path = path;
  const YAML::Node root = bench::ParseYamlFile(path, "experiment file", &e.text);
  bench::YamlReader r(path);
  if (!root || root.IsNull()) r.Fail("", 0, "the experiment file is empty");
  if (!root.IsMap()) r.Fail("", 1, "an experiment file must be a map of keys");
  r.ExpectMap(root, "",
              {"name", "description", "scene", "seed", "targets", "quick_targets", "repeats", "set",
               "grid", "cells", "reference", "paired", "variants"});
  ReadHeader(r, root, &e);
  std::set<std::string> fixed_keys;
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap())
      r.Fail("set", bench::YamlReader::LineOf(set), "expected a map of scene keys to values");
    for (const auto& kv : set) {
      const std::string key = SceneKey(r, kv.first, "set");
      e.fixed.push_back({key,
                         SceneValue(r, kv.second, "set." + key, true),
                         bench::YamlReader::LineOf(kv.first),
                         {}});
      fixed_keys.insert(key);
    }
  }
  // The swept points: a grid or a list of cells.
  const YAML::Node grid = root["grid"], cells = root["cells"];
  if (grid && cells)
    r.Fail("cells", bench::YamlReader::LineOf(cells), "give either grid or cells, not both");
  if (!grid && !cells) {
    r.Fail("grid", 0, "missing: a grid of values to sweep, e.g. grid: {belt.speed: [0.3, 0.5]}");
  }
  std::vector<Point> points =
      grid ? ReadGrid(r, grid, fixed_keys, &e) : ReadCellList(r, cells, fixed_keys, &e);
  if (const YAML::Node variants = root["variants"]) {
    points = ReadVariants(r, variants, fixed_keys, points, &e);
  }
  if (points.size() * static_cast<std::size_t>(e.repeats) > static_cast<std::size_t>(kMaxCells)) {
    r.Fail("repeats", bench::YamlReader::LineOf(root["repeats"]),
           "more than " + std::to_string(kMaxCells) + " cells");
  }
  if (const YAML::Node paired = root["paired"]) {
    if (!paired.IsSequence()) {
      r.Fail("paired", bench::YamlReader::LineOf(paired), "expected a list of grid keys");
    }
    for (std::size_t i = 0; i < paired.size(); ++i) {
      const std::string key =
          r.As<std::string>(paired[i], "paired[" + std::to_string(i) + "]", "a grid key");
      if (std::find(e.grid_keys.begin(), e.grid_keys.end(), key) == e.grid_keys.end()) {
        r.Fail("paired[" + std::to_string(i) + "]", bench::YamlReader::LineOf(paired[i]),
               "'" + key + "' is not a grid key");
      }
      e.paired.push_back(key);
    }
  }
  MakeCells(points, &e);
  // Every value must be valid for the scene before anything runs.
  for (const ExperimentCell& cell : e.cells) (void)ConfigForCell(e, cell, false);
  return e;
}

void AddSetFile(const std::string& path, Experiment* e) {
  for (const bench::SetFileEntry& s : bench::ReadSetFile(path))
    e->fixed.push_back({s.key, s.value, s.line, path});
  for (const ExperimentCell& cell : e->cells) (void)ConfigForCell(*e, cell, false);
}

bench::TubeBenchConfig ConfigForCell(const Experiment& e, const ExperimentCell& cell, bool quick,
                                     const std::vector<std::string>& extra) {
  bench::SceneLoadOptions load;
  std::vector<const ExperimentParam*> given;
  for (const ExperimentParam& p : e.fixed) given.push_back(&p);
  for (const ExperimentParam& p : cell.params) {
    if (p.key != kVariantKey || e.variants.empty()) {
      given.push_back(&p);
      continue;
    }
    for (const ExperimentVariant& v : e.variants) {
      if (v.name != p.value) continue;
      for (const ExperimentParam& o : v.overrides) given.push_back(&o);
    }
  }
  for (const ExperimentParam* p : given) load.overrides.push_back(p->key + "=" + p->value);
  load.overrides.push_back("targets.count=" + std::to_string(quick ? e.quick_targets : e.targets));
  load.overrides.insert(load.overrides.end(), extra.begin(), extra.end());
  load.seed = cell.seed;
  bench::TubeBenchConfig config;
  try {
    config = bench::LoadScene(e.scene_path, load);
  } catch (const InputError& ex) {
    if (ex.file().rfind("--set ", 0) != 0) throw;  // an error in the scene file itself
    for (const std::string& o : extra) {
      if (ex.file() == "--set " + o) throw;  // the caller's own override: it names itself
    }
    // Report it where the experiment gave the value.
    const ExperimentParam* source = nullptr;
    for (const ExperimentParam* p : given) {
      if (ex.key() == p->key || ex.key().rfind(p->key + ".", 0) == 0 ||
          p->key.rfind(ex.key() + ".", 0) == 0) {
        source = p;
      }
    }
    if (!source) throw InputError(e.path, "targets", 0, ex.message());
    throw InputError(source->file.empty() ? e.path : source->file, source->key, source->line,
                     ex.message() + " (scene " + e.scene_path + ", cell " + cell.key + ")");
  }
  if (!config.rig.world.targets.list.empty()) {
    throw InputError(e.path, "scene", 0,
                     "the scene lists its targets (targets.list); a sweep needs a counted scene");
  }
  return config;
}

}  // namespace silbench::experiments
