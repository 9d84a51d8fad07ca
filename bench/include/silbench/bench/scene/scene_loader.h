// Scene files (YAML) → validated bench configs (tube_bench_config.h, litchi_bench_config.h).
//
// Every error is an InputError that names the file, the dotted key and the 1-based line: unknown
// keys, wrong types, out-of-range or non-finite values, missing assets. Values given with
// `--set key=value` override the file before validation; errors in them name the --set argument.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::bench {

// The detector model a tube scene runs when its detector is onnx and it names no model: the
// model trained on the bench's own images (assets/models/README.md), in the assets folder.
inline constexpr const char* kShippedDetectorModel = "models/tube_yolo.onnx";
// The litchi scenes' learned fruit perception (assets/models/README.md): an instance segmenter
// trained on orchard images, classes 0 ripe fruit, 1 half-mature fruit, 2 cluster. A litchi
// scene's onnx detector or segmenter that names no model runs it, keeping fruit-track's and
// the picking segmenter's fruits (classes 0 and 1) and preposition's clusters (class 2) unless
// the scene says which classes.
inline constexpr const char* kShippedLitchiModel = "models/litchi_seg.onnx";
inline constexpr int kShippedLitchiClusterClass = 2;

struct SceneLoadOptions {
  std::vector<std::string> overrides;  // "key=value", value in YAML syntax ("0.5", "[0, 1, 2]")
  // Where an override came from when it was a file's (--set-file): key -> (file, line); a value
  // the scene rejects is reported there.
  std::map<std::string, std::pair<std::string, int>> override_origins;
  std::optional<std::uint64_t> seed;  // replaces the file's `seed`
  // Directory that relative asset names resolve against. Empty: the scene file's `assets_dir`
  // key (default "../assets", relative to the scene file's folder).
  std::string assets_dir;
  // Also the checks of the `dataset:` section that join it with other sections (its frame stride
  // against camera.fps): only `silbench dataset` uses that section.
  bool for_dataset = false;
};

// A --set-file: YAML with a `set:` map of dotted scene keys to values (what `silbench calibrate`
// writes as calibrated.yaml). Appends its overrides to `options` (so --set values given after it
// win) with their file and line. Throws InputError naming the file, key and line.
void AddSetFile(const std::string& path, SceneLoadOptions* options);

// The same file's overrides as (key, value, line), in file order.
struct SetFileEntry {
  std::string key, value;
  int line = 0;
};
// InputError as AddSetFile's.
std::vector<SetFileEntry> ReadSetFile(const std::string& path);

// A tube trigger-bench scene.
TubeBenchConfig LoadScene(const std::string& path, const SceneLoadOptions& options = {});

// Parses YAML text as if it were the file `display_name` (for tests and embedded scenes).
TubeBenchConfig LoadSceneFromString(const std::string& yaml_text, const std::string& display_name,
                                    const std::string& base_dir,
                                    const SceneLoadOptions& options = {});

enum class Bench { kTube, kLitchi };
// Which bench a scene file describes: its `bench` key (litchi), the tube bench without one.
// Any other word is the tube bench here; InputError when the file is unreadable or not YAML.
Bench SceneBench(const std::string& path);

// A litchi picking-bench scene (bench: litchi), with the same error reporting and overrides.
LitchiBenchConfig LoadLitchiScene(const std::string& path, const SceneLoadOptions& options = {});
// The same from YAML text, as if it were the file `display_name` in the folder `base_dir`.
LitchiBenchConfig LoadLitchiSceneFromString(const std::string& yaml_text,
                                            const std::string& display_name,
                                            const std::string& base_dir,
                                            const SceneLoadOptions& options = {});

}  // namespace silbench::bench
