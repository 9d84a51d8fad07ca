// Helpers shared by the tests: the project's scene and asset folders, scene loading with
// overrides, a scratch folder under the build tree.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "silbench/sim/scene/scene_loader.h"

namespace silbench::testing {

inline std::string SourceDir() { return SILBENCH_SOURCE_DIR; }
inline std::string BuildDir() { return SILBENCH_BINARY_DIR; }
inline std::string BenchScene() { return SourceDir() + "/scenes/tube_bench.yaml"; }

inline sim::SceneConfig LoadBench(const std::vector<std::string>& overrides = {}) {
  sim::SceneLoadOptions o;
  o.overrides = overrides;
  return sim::LoadScene(BenchScene(), o);
}

// A fresh, empty folder under the build tree for one test.
inline std::string ScratchDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(BuildDir()) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace silbench::testing
