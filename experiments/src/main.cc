// silbench: the command-line entry point. Exit codes: 0 success, 1 failure, 2 bad input.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>

#include "silbench/core/errors.h"
#include "silbench/experiments/render_job.h"
#include "silbench/experiments/run_job.h"
#include "silbench/sim/scene/scene_loader.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// The options every scene-driven command shares.
struct SceneArgs {
  std::string scene;
  std::vector<std::string> overrides;
  std::optional<long long> seed;

  void AddTo(CLI::App* cmd) {
    cmd->add_option("SCENE", scene, "Scene file (YAML), e.g. scenes/tube_bench.yaml")->required();
    cmd->add_option("--set", overrides,
                    "Override a scene value, key=value in YAML syntax (repeatable),\n"
                    "e.g. --set belt.speed=0.7 --set targets.tube.diameter=0.04");
    cmd->add_option("--seed", seed, "Run seed (replaces the scene's seed; >= 0)");
  }

  silbench::sim::SceneConfig Load(std::vector<std::string> extra = {}) const {
    silbench::sim::SceneLoadOptions load;
    load.overrides = overrides;
    load.overrides.insert(load.overrides.end(), extra.begin(), extra.end());
    if (seed) {
      if (*seed < 0) throw silbench::InputError("--seed", "--seed", 0, "must be >= 0");
      load.seed = static_cast<std::uint64_t>(*seed);
    }
    return silbench::sim::LoadScene(scene, load);
  }
};

}  // namespace

int main(int argc, char** argv) {
  // Every frame allocates a few MB of images; keep freed blocks in the heap instead of
  // returning them to the kernel each time (page faults cost ~2 ms a frame otherwise).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{
      "SILBench: a simulation-in-the-loop test bench for agricultural-robot vision.\n"
      "Simulates the conveyor trigger bench (Bullet), renders its RGB-D camera (OSMesa) and\n"
      "scores the perception stack (detector -> ByteTrack -> PTA) against the laser beams."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "silbench 0.1.0");

  CLI::App* render = app.add_subcommand(
      "render",
      "Simulate a scene and write N camera frames with ground truth.\n"
      "Per frame: frame_NNNNNN_rgb.png (RGB8), frame_NNNNNN_depth.png (uint16 mm,\n"
      "0 = invalid), frame_NNNNNN_ids.png (uint16 instance ids, 0 = background) and\n"
      "frame_NNNNNN.json (time_ns, intrinsics, X_WC, objects). Also beams.csv,\n"
      "laser.csv, targets.csv, trajectory.csv and run.json.");
  SceneArgs render_args;
  render_args.AddTo(render);
  silbench::experiments::RenderJobOptions render_options;
  render
      ->add_option("--frames,-n", render_options.frames, "Number of frames to render (1..1000000)")
      ->default_val(30);
  render
      ->add_option("--out,-o", render_options.out_dir,
                   "Output folder (must not exist or be empty; written atomically)")
      ->required();

  CLI::App* run = app.add_subcommand(
      "run",
      "Run the closed loop: the bench's frames through the perception stack on an emulated\n"
      "edge device, scored against the laser beams (calibration passes first).\n"
      "Writes summary.json (ptrig, triggered, total, err_mean_m, err_std_m, t_mean_s, ...),\n"
      "targets.csv (one row per target), trace.csv (time_ns, laser, pta, belt speed),\n"
      "trace.png (the two signals, Fig. 11 style), tracks.csv, detections.csv, events.csv.");
  SceneArgs run_args;
  run_args.AddTo(run);
  silbench::experiments::RunJobOptions run_options;
  int targets = 0;
  run->add_option("--out,-o", run_options.out_dir,
                  "Output folder (must not exist or be empty; written atomically)")
      ->required();
  run->add_option("--targets,-t", targets,
                  "Number of tubes to pass (replaces targets.count; 1..100000)");
  run->add_flag("--video", run_options.video,
                "Also write video/frame_NNNNNN.png: each frame with detections, track ids,\n"
                "the trigger line (red while the PTA output is high) and the time");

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

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  try {
    if (render->parsed()) {
      render_options.progress = tty;
      silbench::experiments::RunRenderJob(render_args.Load(), render_options, std::cout);
    } else if (run->parsed()) {
      std::vector<std::string> extra;
      if (run->count("--targets") > 0) {
        if (targets < 1 || targets > 100000) {
          throw silbench::InputError("--targets", "--targets", 0,
                                     "must be in [1, 100000], got " + std::to_string(targets));
        }
        extra.push_back("targets.count=" + std::to_string(targets));
      }
      const silbench::sim::SceneConfig config = run_args.Load(extra);
      if (run->count("--targets") > 0 && !config.targets.list.empty()) {
        throw silbench::InputError(
            "--targets", "--targets", 0,
            "the scene lists its targets (targets.list); --targets needs a counted scene");
      }
      run_options.progress = tty;
      silbench::experiments::RunBenchJob(config, run_options, std::cout);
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
