// Helpers shared by the tests: the project's scene and asset folders, scene loading with
// overrides, a scratch folder under the build tree.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "silbench/bench/scene/scene_loader.h"

namespace silbench::testing {

inline std::string SourceDir() { return SILBENCH_SOURCE_DIR; }
inline std::string BuildDir() { return SILBENCH_BINARY_DIR; }
inline std::string BenchScene() { return SourceDir() + "/scenes/tube_bench.yaml"; }

inline silbench::bench::TubeBenchConfig LoadBench(const std::vector<std::string>& overrides = {}) {
  silbench::bench::SceneLoadOptions o;
  o.overrides = overrides;
  return silbench::bench::LoadScene(BenchScene(), o);
}

// The whole file ("" when it cannot be read).
inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh, empty folder under the build tree for one test.
inline std::string ScratchDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(BuildDir()) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// Runs `command` through the shell with stdout and stderr captured into `output` (when given);
// returns its exit code (-1 when it did not exit normally).
inline int RunCapturing(const std::string& command, const std::string& log_name,
                        std::string* output) {
  const std::filesystem::path dir = std::filesystem::path(BuildDir()) / "test_scratch";
  std::filesystem::create_directories(dir);
  // One log per test process: ctest -j runs the tests of one suite side by side.
  const std::string log = (dir / (log_name + "." + std::to_string(::getpid()))).string();
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  if (output) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *output = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace silbench::testing
