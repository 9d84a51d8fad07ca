// The one strict YAML reader of SILBench's input files (scenes, experiments, expectations):
// every key must be one the reader asks for, every value of the asked-for type, and every error
// is an InputError naming the file, the dotted key and the 1-based line. It remembers the line
// of each key it has seen, so a ConfigError from a later Validate() can be reported at the line
// that set the value; values given with `--set key=value` are reported as that --set argument.
//
// Private to experiments/ (yaml-cpp stays out of public headers).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"

namespace silbench::bench {

class YamlReader {
 public:
  // `overrides`: key -> value of the --set arguments that were applied to the tree; `origins`:
  // key -> (file, line) of those that came from a file (--set-file).
  explicit YamlReader(std::string file, std::map<std::string, std::string> overrides = {},
                      std::map<std::string, std::pair<std::string, int>> origins = {});

  [[noreturn]] void Fail(const std::string& key, int line, const std::string& message) const;
  // A ConfigError of a Validate(), at the line of its key (or of the nearest parent seen).
  [[noreturn]] void Fail(const ConfigError& error) const;

  static int LineOf(const YAML::Node& node);
  static std::string Join(const std::string& path, const std::string& key);

  // Checks that `map` (at `path`) is a map whose keys are all in `allowed`; notes their lines.
  // Unknown keys are reported with the list of allowed ones, in the order given.
  void ExpectMap(const YAML::Node& map, const std::string& path,
                 const std::vector<std::string>& allowed);

  // Each reads map[key] into *out when the key is there and leaves *out alone otherwise.
  template <typename T>
  void Scalar(const YAML::Node& map, const std::string& path, const char* key, T* out,
              const char* what) {
    const YAML::Node n = map[key];
    if (!n) return;
    const std::string full = Join(path, key);
    if (!n.IsScalar()) Fail(full, LineOf(n), std::string("expected ") + what);
    try {
      *out = n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(full, LineOf(n), std::string("expected ") + what + ", got '" + n.Scalar() + "'");
    }
  }
  void Number(const YAML::Node& map, const std::string& path, const char* key, double* out);
  void Integer(const YAML::Node& map, const std::string& path, const char* key, int* out);
  void Bool(const YAML::Node& map, const std::string& path, const char* key, bool* out);
  void String(const YAML::Node& map, const std::string& path, const char* key, std::string* out);
  void Vector3(const YAML::Node& map, const std::string& path, const char* key,
               Eigen::Vector3d* out);
  void RangeOf(const YAML::Node& map, const std::string& path, const char* key, Range* out);
  // A list of exactly `count` numbers.
  void Numbers(const YAML::Node& map, const std::string& path, const char* key, double* out,
               int count);
  // The scalar `node` itself as a T (for list items and values not looked up by key).
  template <typename T>
  T As(const YAML::Node& node, const std::string& key, const char* what) const {
    if (!node.IsScalar()) Fail(key, LineOf(node), std::string("expected ") + what);
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, LineOf(node), std::string("expected ") + what + ", got '" + node.Scalar() + "'");
    }
  }
  // An integer node in [lo, hi].
  long long IntegerIn(const YAML::Node& node, const std::string& key, long long lo,
                      long long hi) const;

  // A word out of a closed set, mapped to its enum value.
  template <typename E>
  void Choice(const YAML::Node& node, const std::string& key,
              const std::vector<std::pair<const char*, E>>& choices, E* out) {
    std::string word;
    if (node.IsScalar()) word = node.Scalar();
    for (const auto& [name, value] : choices) {
      if (node.IsScalar() && word == name) {
        *out = value;
        return;
      }
    }
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + std::string(c.first);
    Fail(key, LineOf(node), "must be one of " + list + ", got '" + word + "'");
  }

  // Line of `key` as seen (falls back to its parents: "a.b[2].c" → "a.b[2]" → "a.b" → "a").
  int LineFor(std::string key) const;
  void NoteLine(const std::string& key, int line) { lines_[key] = line; }
  // Whether a --set argument gave `key` (or a section above it).
  bool Overridden(const std::string& key) const;

 private:
  std::string file_;
  std::map<std::string, std::string> overrides_;
  std::map<std::string, std::pair<std::string, int>> origins_;
  std::map<std::string, int> lines_;
};

// A key of a section and how to read it: a table of these describes a section in one place.
struct Field {
  const char* name;
  std::function<void(YamlReader&, const YAML::Node& map, const std::string& path)> read;
};
Field Num(const char* name, double* out);
Field Int(const char* name, int* out);
Field Text(const char* name, std::string* out);
Field Flag(const char* name, bool* out);
Field Vec(const char* name, Eigen::Vector3d* out);
Field Span(const char* name, Range* out);
Field Coefficients(const char* name, std::array<double, 5>* out);  // [k1, k2, p1, p2, k3]
// A procedural texture variant: an integer in [0, 2^64 - 1] (0: the asset's own texture).
Field Variant(const char* name, std::uint64_t* out);
template <typename E>
Field Pick(const char* name, E* out, std::vector<std::pair<const char*, E>> choices) {
  return {name, [name, out, choices](YamlReader& r, const YAML::Node& m, const std::string& p) {
            if (const YAML::Node n = m[name]) r.Choice(n, YamlReader::Join(p, name), choices, out);
          }};
}

// Checks the section's keys (the fields' and `sections`, read by the caller) and reads the fields.
void ReadFields(YamlReader& reader, const YAML::Node& map, const std::string& path,
                const std::vector<Field>& fields, const std::vector<std::string>& sections = {});

// The file's YAML tree (InputError naming the file and line for unreadable or invalid YAML);
// `what` names the file in messages ("scene file"). With `text`, the file's bytes too.
YAML::Node ParseYamlFile(const std::string& path, const char* what, std::string* text = nullptr);
YAML::Node ParseYamlText(const std::string& text, const std::string& display_name);

}  // namespace silbench::bench
