#include "cli/scene_args.h"

#include "silbench/core/errors.h"

namespace silbench::cli {

void SceneArgs::AddTo(CLI::App* cmd, const std::string& example, const std::string& set_example) {
  cmd->add_option("SCENE", scene, "Scene file (YAML), e.g. " + example)->required();
  cmd->add_option("--set", overrides,
                  "Override a scene value, key=value in YAML syntax (repeatable),\n"
                  "e.g. " +
                      set_example);
  cmd->add_option("--set-file", set_file,
                  "Scene overrides from a file with a `set:` map of dotted keys to values\n"
                  "(applied before --set), e.g. a calibrated.yaml of silbench calibrate")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", seed, "Run seed (replaces the scene's seed; >= 0)");
}

std::optional<std::uint64_t> SceneArgs::Seed() const {
  if (!seed) return std::nullopt;
  if (*seed < 0) throw InputError("--seed", "--seed", 0, "must be >= 0");
  return static_cast<std::uint64_t>(*seed);
}

silbench::bench::SceneLoadOptions SceneArgs::LoadOptions(
    const std::vector<std::string>& extra) const {
  silbench::bench::SceneLoadOptions load;
  if (!set_file.empty()) silbench::bench::AddSetFile(set_file, &load);
  load.overrides.insert(load.overrides.end(), overrides.begin(), overrides.end());
  load.overrides.insert(load.overrides.end(), extra.begin(), extra.end());
  load.seed = Seed();
  return load;
}

}  // namespace silbench::cli
