// The options every scene-driven subcommand shares: SCENE, --set key=value, --seed.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "silbench/bench/scene/scene_loader.h"

namespace silbench::cli {

struct SceneArgs {
  std::string scene;
  std::vector<std::string> overrides;
  std::string set_file;  // --set-file: overrides from a file, applied before --set
  std::optional<long long> seed;

  void AddTo(
      CLI::App* cmd, const std::string& example = "scenes/tube_bench.yaml",
      const std::string& set_example = "--set belt.speed=0.7 --set targets.tube.diameter=0.04");

  // The --seed value (InputError when negative).
  std::optional<std::uint64_t> Seed() const;
  // The loader's options: the --set-file's overrides, the --set ones, then `extra`; the seed.
  silbench::bench::SceneLoadOptions LoadOptions(const std::vector<std::string>& extra = {}) const;
};

}  // namespace silbench::cli
