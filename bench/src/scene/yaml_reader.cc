#include "yaml_reader.h"

#include <yaml-cpp/depthguard.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace silbench::bench {

YamlReader::YamlReader(std::string file, std::map<std::string, std::string> overrides,
                       std::map<std::string, std::pair<std::string, int>> origins)
    : file_(std::move(file)), overrides_(std::move(overrides)), origins_(std::move(origins)) {}

void YamlReader::Fail(const std::string& key, int line, const std::string& message) const {
  // A key an override gave, a section an override created on the way to its key, or a part of
  // an override's value ("a.range.min" of --set a.range=[1, 0]).
  for (const auto& [k, v] : overrides_) {
    if (k == key || k.rfind(key + ".", 0) == 0 || key.rfind(k + ".", 0) == 0 ||
        key.rfind(k + "[", 0) == 0) {
      const auto origin = origins_.find(k);
      if (origin != origins_.end()) {
        throw InputError(origin->second.first, key, origin->second.second, message);
      }
      throw InputError("--set " + k + "=" + v, key, 0, message);
    }
  }
  throw InputError(file_, key, line, message);
}

bool YamlReader::Overridden(const std::string& key) const {
  for (const auto& [k, v] : overrides_) {
    if (k == key || key.rfind(k + ".", 0) == 0) return true;
  }
  return false;
}

void YamlReader::Fail(const ConfigError& error) const {
  Fail(error.key(), LineFor(error.key()), error.message());
}

int YamlReader::LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string YamlReader::Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

void YamlReader::ExpectMap(const YAML::Node& map, const std::string& path,
                           const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(path, LineOf(map), "expected a map of keys");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    const std::string full = Join(path, key);
    bool ok = false;
    for (const std::string& a : allowed) ok |= a == key;
    if (!ok) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(full, LineOf(kv.first), "unknown key; allowed here: " + list);
    }
    lines_[full] = LineOf(kv.first);
  }
}

void YamlReader::Number(const YAML::Node& m, const std::string& p, const char* k, double* out) {
  Scalar(m, p, k, out, "a number");
}
void YamlReader::Integer(const YAML::Node& m, const std::string& p, const char* k, int* out) {
  Scalar(m, p, k, out, "an integer");
}
void YamlReader::Bool(const YAML::Node& m, const std::string& p, const char* k, bool* out) {
  Scalar(m, p, k, out, "true or false");
}
void YamlReader::String(const YAML::Node& m, const std::string& p, const char* k,
                        std::string* out) {
  Scalar(m, p, k, out, "a string");
}

void YamlReader::Vector3(const YAML::Node& map, const std::string& path, const char* key,
                         Eigen::Vector3d* out) {
  const YAML::Node n = map[key];
  if (!n) return;
  const std::string full = Join(path, key);
  if (!n.IsSequence() || n.size() != 3) Fail(full, LineOf(n), "expected a list of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    try {
      (*out)[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(full, LineOf(n[i]), "expected a list of 3 numbers");
    }
  }
}

void YamlReader::Numbers(const YAML::Node& map, const std::string& path, const char* key,
                         double* out, int count) {
  const YAML::Node n = map[key];
  if (!n) return;
  const std::string full = Join(path, key);
  const std::string expected = "expected a list of " + std::to_string(count) + " numbers";
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(count)) {
    Fail(full, LineOf(n), expected);
  }
  for (int i = 0; i < count; ++i) {
    try {
      out[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(full, LineOf(n[i]), expected);
    }
  }
}

void YamlReader::RangeOf(const YAML::Node& map, const std::string& path, const char* key,
                         Range* out) {
  const YAML::Node n = map[key];
  if (!n) return;
  const std::string full = Join(path, key);
  if (!n.IsSequence() || n.size() != 2) Fail(full, LineOf(n), "expected [min, max]");
  try {
    out->min = n[0].as<double>();
    out->max = n[1].as<double>();
  } catch (const YAML::Exception&) {
    Fail(full, LineOf(n), "expected [min, max], two numbers");
  }
}

long long YamlReader::IntegerIn(const YAML::Node& n, const std::string& key, long long lo,
                                long long hi) const {
  const long long v = As<long long>(n, key, "an integer");
  if (v < lo || v > hi) {
    Fail(key, LineOf(n),
         "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
             std::to_string(v));
  }
  return v;
}

int YamlReader::LineFor(std::string key) const {
  while (!key.empty()) {
    auto it = lines_.find(key);
    if (it != lines_.end()) return it->second;
    const auto cut = key.find_last_of(".[");
    if (cut == std::string::npos) break;
    key = key.substr(0, cut);
  }
  return 0;
}

Field Num(const char* name, double* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.Number(m, p, name, out);
          }};
}
Field Int(const char* name, int* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.Integer(m, p, name, out);
          }};
}
Field Text(const char* name, std::string* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.String(m, p, name, out);
          }};
}
Field Flag(const char* name, bool* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.Bool(m, p, name, out);
          }};
}
Field Vec(const char* name, Eigen::Vector3d* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.Vector3(m, p, name, out);
          }};
}
Field Coefficients(const char* name, std::array<double, 5>* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.Numbers(m, p, name, out->data(), 5);
          }};
}
Field Variant(const char* name, std::uint64_t* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m[name];
            if (!n) return;
            const char* what = "an integer in [0, 18446744073709551615]";
            if (n.IsScalar() && !n.Scalar().empty() && n.Scalar()[0] == '-') {
              r.Fail(YamlReader::Join(p, name), YamlReader::LineOf(n),
                     std::string("expected ") + what + ", got '" + n.Scalar() + "'");
            }
            unsigned long long v = 0;
            r.Scalar(m, p, name, &v, what);
            *out = v;
          }};
}
Field Span(const char* name, Range* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            r.RangeOf(m, p, name, out);
          }};
}

void ReadFields(YamlReader& r, const YAML::Node& n, const std::string& path,
                const std::vector<Field>& fields, const std::vector<std::string>& sections) {
  std::vector<std::string> names = sections;
  for (const Field& f : fields) names.push_back(f.name);
  r.ExpectMap(n, path, names);
  for (const Field& f : fields) f.read(r, n, path);
}

namespace {

constexpr int kMaxYamlDepth = 64;

// What yaml-cpp accepts and a configuration must not have: a key given twice in one map (yaml-cpp
// keeps both, and a lookup finds the first), a key that is a list or a map (`? [a, b] : c`), and
// nesting deeper than any file of the project needs.
void CheckStructure(const YAML::Node& n, const std::string& file, const std::string& path,
                    int depth) {
  if (depth > kMaxYamlDepth) {
    throw InputError(file, path, YamlReader::LineOf(n),
                     "nested deeper than " + std::to_string(kMaxYamlDepth) + " levels");
  }
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      CheckStructure(n[i], file, path + "[" + std::to_string(i) + "]", depth + 1);
    }
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> seen;
  for (const auto& kv : n) {
    const int line = YamlReader::LineOf(kv.first);
    if (!kv.first.IsScalar()) {
      throw InputError(file, path, line,
                       "a key must be a name, not a list or a map (YAML complex key '?')");
    }
    const std::string key = kv.first.Scalar();
    const std::string full = path.empty() ? key : path + "." + key;
    const auto [first, inserted] = seen.emplace(key, line);
    if (!inserted) {
      throw InputError(file, full, line,
                       "duplicate key: given at line " + std::to_string(first->second) +
                           " and again at line " + std::to_string(line));
    }
    CheckStructure(kv.second, file, full, depth + 1);
  }
}

}  // namespace

YAML::Node ParseYamlText(const std::string& text, const std::string& display_name) {
  try {
    YAML::Node root = YAML::Load(text);
    CheckStructure(root, display_name, "", 0);
    return root;
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(
        display_name, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
        "invalid YAML: nested deeper than " + std::to_string(kMaxYamlDepth) + " levels");
  } catch (const YAML::Exception& e) {
    throw InputError(display_name, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
                     "invalid YAML (not valid YAML 1.2): " + e.msg);
  }
}

YAML::Node ParseYamlFile(const std::string& path, const char* what, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "", 0, std::string("cannot open the ") + what);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (text) *text = ss.str();
  return ParseYamlText(ss.str(), path);
}

}  // namespace silbench::bench
