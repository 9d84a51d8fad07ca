// silbench: the command-line entry point. Exit codes: 0 success, 1 failure, 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>

#include "silbench/core/errors.h"
#include "silbench/experiments/render_job.h"
#include "silbench/sim/scene/scene_loader.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "SILBench: a simulation-in-the-loop test bench for agricultural-robot vision.\n"
      "Simulates the conveyor trigger bench (Bullet) and renders its RGB-D camera (OSMesa)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "silbench 0.1.0");

  CLI::App* render = app.add_subcommand(
      "render",
      "Simulate a scene and write N camera frames with ground truth.\n"
      "Per frame: frame_NNNNNN_rgb.png (RGB8), frame_NNNNNN_depth.png (uint16 mm,\n"
      "0 = invalid), frame_NNNNNN_ids.png (uint16 instance ids, 0 = background) and\n"
      "frame_NNNNNN.json (time_ns, intrinsics, X_WC, objects). Also beams.csv,\n"
      "laser.csv, targets.csv, trajectory.csv and run.json.");
  std::string scene_path;
  silbench::experiments::RenderJobOptions options;
  std::vector<std::string> overrides;
  std::optional<long long> seed;
  render->add_option("SCENE", scene_path, "Scene file (YAML), e.g. scenes/tube_bench.yaml")
      ->required();
  render->add_option("--frames,-n", options.frames, "Number of frames to render (1..1000000)")
      ->default_val(30);
  render
      ->add_option("--out,-o", options.out_dir,
                   "Output folder (must not exist or be empty; written atomically)")
      ->required();
  render->add_option("--set", overrides,
                     "Override a scene value, key=value in YAML syntax (repeatable),\n"
                     "e.g. --set belt.speed=0.7 --set targets.tube.diameter=0.04");
  render->add_option("--seed", seed, "Run seed (replaces the scene's seed; >= 0)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (render->parsed()) {
      silbench::sim::SceneLoadOptions load;
      load.overrides = overrides;
      if (seed) {
        if (*seed < 0) throw silbench::InputError("--seed", "--seed", 0, "must be >= 0");
        load.seed = static_cast<std::uint64_t>(*seed);
      }
      const silbench::sim::SceneConfig config = silbench::sim::LoadScene(scene_path, load);
      options.progress = ::isatty(STDERR_FILENO) != 0;
      silbench::experiments::RunRenderJob(config, options, std::cout);
    }
  } catch (const silbench::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "failed: " << e.what() << "\n";
    return kExitFailure;
  }
  return 0;
}
