// --set-file: a file of scene overrides (`set:` map), e.g. silbench calibrate's calibrated.yaml.
#include <yaml-cpp/yaml.h>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "yaml_reader.h"

namespace silbench::bench {
namespace {

// A value as YAML flow text ("0.25", "[1, 2]", "true"), as --set would give it.
std::string FlowText(const YAML::Node& value) {
  YAML::Emitter out;
  out.SetSeqFormat(YAML::Flow);
  out.SetMapFormat(YAML::Flow);
  out << value;
  return out.c_str();
}

}  // namespace

std::vector<SetFileEntry> ReadSetFile(const std::string& path) {
  const YAML::Node root = ParseYamlFile(path, "set file");
  if (!root || !root.IsMap()) {
    throw InputError(path, "", 1, "a set file is a map with a `set:` map of scene keys to values");
  }
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "set") {
      throw InputError(path, k, YamlReader::LineOf(kv.first),
                       "unknown key; a set file has only `set:` (dotted scene keys to values)");
    }
  }
  const YAML::Node set = root["set"];
  if (!set || !set.IsMap()) {
    throw InputError(path, "set", set ? YamlReader::LineOf(set) : 1,
                     "expected a map of dotted scene keys to values, e.g. belt.speed: 0.5");
  }
  std::vector<SetFileEntry> entries;
  for (const auto& kv : set) {
    SetFileEntry e;
    e.key = kv.first.as<std::string>();
    e.line = YamlReader::LineOf(kv.first);
    if (e.key.empty() || e.key.front() == '.' || e.key.back() == '.' ||
        e.key.find("..") != std::string::npos) {
      throw InputError(path, "set." + e.key, e.line, "expected a dotted scene key");
    }
    if (kv.second.IsMap() || !kv.second.IsDefined() || kv.second.IsNull()) {
      throw InputError(path, "set." + e.key, e.line,
                       "expected a value (a number, word, flag or list), not a map; write "
                       "nested keys dotted, e.g. camera.gain: 2");
    }
    e.value = FlowText(kv.second);
    for (const SetFileEntry& other : entries) {
      if (other.key == e.key) {
        throw InputError(path, "set." + e.key, e.line,
                         "given twice (first at line " + std::to_string(other.line) + ")");
      }
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

void AddSetFile(const std::string& path, SceneLoadOptions* options) {
  for (const SetFileEntry& e : ReadSetFile(path)) {
    options->overrides.push_back(e.key + "=" + e.value);
    options->override_origins[e.key] = {path, e.line};
  }
}

}  // namespace silbench::bench
