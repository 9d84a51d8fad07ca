// silbench: the command-line entry point. Exit codes: 0 success, 1 failure, 2 bad input.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>

#include "silbench/core/errors.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/check_job.h"
#include "silbench/experiments/dataset.h"
#include "silbench/experiments/experiment.h"
#include "silbench/io/output_dir.h"
#include "silbench/experiments/picking_job.h"
#include "silbench/experiments/render_job.h"
#include "silbench/experiments/run_job.h"
#include "silbench/experiments/sweep.h"
#include "silbench/experiments/track_job.h"
#include "silbench/experiments/scene/scene_loader.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// The options every scene-driven command shares.
struct SceneArgs {
  std::string scene;
  std::vector<std::string> overrides;
  std::optional<long long> seed;

  void AddTo(
      CLI::App* cmd, const std::string& example = "scenes/tube_bench.yaml",
      const std::string& set_example = "--set belt.speed=0.7 --set targets.tube.diameter=0.04") {
    cmd->add_option("SCENE", scene, "Scene file (YAML), e.g. " + example)->required();
    cmd->add_option("--set", overrides,
                    "Override a scene value, key=value in YAML syntax (repeatable),\n"
                    "e.g. " +
                        set_example);
    cmd->add_option("--seed", seed, "Run seed (replaces the scene's seed; >= 0)");
  }

  silbench::experiments::TubeBenchConfig Load(std::vector<std::string> extra = {}) const {
    silbench::experiments::SceneLoadOptions load;
    load.overrides = overrides;
    load.overrides.insert(load.overrides.end(), extra.begin(), extra.end());
    if (seed) {
      if (*seed < 0) throw silbench::InputError("--seed", "--seed", 0, "must be >= 0");
      load.seed = static_cast<std::uint64_t>(*seed);
    }
    return silbench::experiments::LoadScene(scene, load);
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
      "scores the perception stack (detector -> ByteTrack -> PTA) against the laser beams;\n"
      "sweeps experiments, runs the litchi picking bench and writes labelled training data."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "silbench " + silbench::experiments::SilbenchVersion() + " (" +
                                        silbench::experiments::BuildGitCommit() + ")");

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
      "trace.png (the two signals, Fig. 11 style), tracks.csv, detections.csv, frames.csv,\n"
      "events.csv (replay detections.csv with `silbench track`).");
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

  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run every cell of an experiment file (a grid over scene keys, e.g. "
      "experiments/table5.yaml)\n"
      "as an independent, deterministic closed-loop run, on parallel worker processes.\n"
      "Resumable: finished cells are kept under DIR/cells; run the same command again to\n"
      "finish an interrupted sweep. When every cell is there, writes DIR/results.csv (one row\n"
      "per cell), regression.json (the T(d, v) model), plots/*.png, report.html and\n"
      "MANIFEST.sha256.");
  std::string experiment_path;
  silbench::experiments::SweepOptions sweep_options;
  std::string shard;
  sweep->add_option("EXPERIMENT", experiment_path, "Experiment file (YAML)")->required();
  sweep
      ->add_option("--out,-o", sweep_options.out_dir,
                   "Output folder: new, empty, or one this experiment started (resumes it)")
      ->required();
  sweep->add_option("--jobs,-j", sweep_options.jobs,
                    "Worker processes (1..256; default: one per core)");
  sweep->add_flag("--quick", sweep_options.quick,
                  "A first look: the experiment's quick_targets per cell instead of targets");
  sweep->add_option("--shard", shard,
                    "I/N: run only the cells with index % N == I (one task of an array job,\n"
                    "e.g. Slurm's $SLURM_ARRAY_TASK_ID/N); the report is written by whichever\n"
                    "run finds every cell finished");

  CLI::App* picking = app.add_subcommand(
      "picking",
      "The litchi picking bench: N seeded clusters settle under gravity, the stereo rig and the\n"
      "RGB-D camera see them, and the picking-point methods are scored against the true picking\n"
      "point P'. Writes clusters.csv (one row per cluster and method), summary.json (success\n"
      "within R1 and R2, stereo matching rate, 2D and 3D errors per method) and, with --images,\n"
      "images/cluster_NNN.png.");
  SceneArgs picking_args;
  picking_args.AddTo(picking, "scenes/litchi_bench.yaml",
                     "--set picking.roi_height=0.6 --set cluster.fruits_max=8");
  silbench::experiments::PickingJobOptions picking_options;
  picking->add_option("--clusters,-n", picking_options.clusters, "Clusters (1..100000)")
      ->default_val(10);
  picking
      ->add_option("--out,-o", picking_options.out_dir,
                   "Output folder (must not exist or be empty; written atomically)")
      ->required();
  picking->add_option("--method", picking_options.method, "kmeans_harris, midline or both")
      ->default_val("both");
  picking->add_flag("--images", picking_options.images,
                    "Also write images/cluster_NNN.png: the left image with the ROI, corners,\n"
                    "the Hough line, P (method and mid-line) and the true P'");

  CLI::App* dataset = app.add_subcommand(
      "dataset",
      "Generate labelled synthetic training images from either bench (tube: class tube;\n"
      "litchi: fruit and cluster, optionally stem), with domain randomisation and the trunk\n"
      "paper's augmentations (the scene's dataset: section; README, \"silbench dataset\").\n"
      "Writes the YOLO/Ultralytics layout (images/, labels/, data.yaml), masks/ (uint16\n"
      "instance ids), depth/ (uint16 mm), annotations/instances_SPLIT.json (COCO, RLE masks),\n"
      "meta/NAME.json (intrinsics, X_WC, visibility, randomisation used), MOTChallenge\n"
      "sequences under mot/ (tube bench) and manifest.json (SHA-256 of every file).");
  SceneArgs dataset_args;
  dataset_args.AddTo(dataset, "scenes/tube_bench.yaml",
                     "--set dataset.augment.mode=expand --set dataset.randomize.occluders.max=0");
  silbench::experiments::DatasetOptions dataset_options;
  std::string split_text = "0.8,0.1,0.1";
  dataset->add_option("--images,-n", dataset_options.images, "Images to write (1..1000000)")
      ->default_val(100);
  dataset
      ->add_option("--out,-o", dataset_options.out_dir,
                   "Output folder (must not exist or be empty; written atomically)")
      ->required();
  dataset
      ->add_option("--split", split_text,
                   "train,val,test fractions, assigned per sequence / cluster")
      ->default_val("0.8,0.1,0.1");
  dataset->add_option("--jobs,-j", dataset_options.jobs,
                      "Worker processes (1..256; default: one per core); the files do not\n"
                      "depend on it");

  CLI::App* track = app.add_subcommand(
      "track",
      "Replay recorded detections through ByteTrack and the PTA trigger (the tracker on its\n"
      "own): MOTChallenge det.txt (frame, -1, left, top, w, h, score, ...) or the\n"
      "detections.csv of `silbench run` (with its frames.csv beside it, the replay is exact).\n"
      "Tracker settings, trigger line, frame rate and image size come from the scene.\n"
      "Writes tracks.csv, events.csv and mot/track.txt (MOTChallenge tracker output).");
  silbench::experiments::TrackJobOptions track_options;
  std::string track_scene;
  std::vector<std::string> track_overrides;
  track->add_option("DETECTIONS", track_options.detections, "det.txt or detections.csv")
      ->required();
  track
      ->add_option("--out,-o", track_options.out_dir,
                   "Output folder (must not exist or be empty; written atomically)")
      ->required();
  track->add_option("--scene,--config", track_scene,
                    "Scene file with the perception.* and camera.* settings (default: the\n"
                    "built-in defaults, those of scenes/tube_bench.yaml)");
  track->add_option("--set", track_overrides, "Override a scene value (needs --scene)");
  track->add_option("--frames", track_options.frames,
                    "frames.csv of the run (default: the one beside detections.csv, if any)");

  CLI::App* check = app.add_subcommand(
      "check",
      "A regression gate: run an experiment (sweep), a tube scene (run) or a litchi scene\n"
      "(picking), compare its metrics with an expectations file (bounds, or a baseline with\n"
      "tolerances; per cell or overall) and print a table. Writes DIR/check.json and, with\n"
      "--junit, JUnit XML. Exit 0: every expectation holds; 1: one fails; 2: bad input.\n"
      "The project's own: experiments/expectations/ (README, \"silbench check\").");
  silbench::experiments::CheckOptions check_options;
  check->add_option("TARGET", check_options.target, "Experiment or scene file")->required();
  check->add_option("--expect,-e", check_options.expect, "Expectations file (YAML)")->required();
  check
      ->add_option("--out,-o", check_options.out_dir,
                   "Output folder (must not exist or be empty): the run and check.json")
      ->required();
  check->add_option("--junit", check_options.junit,
                    "Also write JUnit XML here (one test case per metric and cell)");
  check->add_flag("--update-baseline", check_options.update_baseline,
                  "Write the current results as the expectations' baseline file (explicitly\n"
                  "replacing it), then check");
  check->add_option("--jobs,-j", check_options.jobs, "Sweep workers (default: one per core)");

  CLI::App* verify = app.add_subcommand(
      "verify",
      "Check a dataset folder against its manifest.json: every file's SHA-256, nothing\n"
      "missing, nothing added. Exit 0 when all match, 1 when any does not.");
  std::string verify_dir;
  verify->add_option("DIR", verify_dir, "Dataset folder written by silbench dataset")->required();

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
      const silbench::experiments::TubeBenchConfig config = run_args.Load(extra);
      if (run->count("--targets") > 0 && !config.rig.world.targets.list.empty()) {
        throw silbench::InputError(
            "--targets", "--targets", 0,
            "the scene lists its targets (targets.list); --targets needs a counted scene");
      }
      run_options.progress = tty;
      silbench::experiments::RunBenchJob(config, run_options, std::cout);
    } else if (picking->parsed()) {
      silbench::experiments::SceneLoadOptions load;
      load.overrides = picking_args.overrides;
      if (picking_args.seed) {
        if (*picking_args.seed < 0)
          throw silbench::InputError("--seed", "--seed", 0, "must be >= 0");
        load.seed = static_cast<std::uint64_t>(*picking_args.seed);
      }
      const silbench::experiments::LitchiBenchConfig config =
          silbench::experiments::LoadLitchiScene(picking_args.scene, load);
      silbench::io::CheckOutputDirUsable(picking_options.out_dir);
      picking_options.progress = tty;
      const auto rows = silbench::experiments::RunPickingJob(config, picking_options, std::cout);
      std::cout << silbench::experiments::PickingSummaryJson(config, rows);
    } else if (dataset->parsed()) {
      std::optional<std::uint64_t> seed;
      if (dataset_args.seed) {
        if (*dataset_args.seed < 0)
          throw silbench::InputError("--seed", "--seed", 0, "must be >= 0");
        seed = static_cast<std::uint64_t>(*dataset_args.seed);
      }
      dataset_options.split = silbench::experiments::ParseSplit(split_text);
      const silbench::experiments::DatasetScene scene =
          silbench::experiments::LoadDatasetScene(dataset_args.scene, dataset_args.overrides, seed);
      dataset_options.progress = tty;
      const auto outcome = silbench::experiments::RunDataset(scene, dataset_options, std::cerr);
      std::printf("wrote %d images (%d labels) in %d %s to %s: %.1f s, %.1f images/s\n",
                  outcome.images, outcome.labels, outcome.units,
                  scene.litchi ? (outcome.units == 1 ? "cluster" : "clusters")
                               : (outcome.units == 1 ? "sequence" : "sequences"),
                  dataset_options.out_dir.c_str(), outcome.wall_s,
                  outcome.images / std::max(outcome.wall_s, 1e-9));
    } else if (check->parsed()) {
      check_options.progress = tty;
      return silbench::experiments::RunCheck(check_options, std::cout);
    } else if (track->parsed()) {
      silbench::experiments::TubeBenchConfig config;
      if (!track_scene.empty()) {
        silbench::experiments::SceneLoadOptions load;
        load.overrides = track_overrides;
        config = silbench::experiments::LoadScene(track_scene, load);
      } else if (!track_overrides.empty()) {
        throw silbench::InputError("--set", "--set", 0, "needs --scene (the file it changes)");
      }
      silbench::experiments::RunTrackJob(config, track_options, std::cout);
    } else if (verify->parsed()) {
      const int bad = silbench::experiments::VerifyDataset(verify_dir, std::cout);
      if (bad > 0) {
        std::cout << bad << " file(s) do not match " << verify_dir << "/manifest.json\n";
        return kExitFailure;
      }
      std::cout << "all files match " << verify_dir << "/manifest.json\n";
    } else if (sweep->parsed()) {
      if (!shard.empty()) {
        const auto slash = shard.find('/');
        try {
          if (slash == std::string::npos) throw std::invalid_argument("no slash");
          std::size_t a = 0, b = 0;
          sweep_options.shard_index = std::stoi(shard.substr(0, slash), &a);
          sweep_options.shard_count = std::stoi(shard.substr(slash + 1), &b);
          if (a != slash || b != shard.size() - slash - 1) throw std::invalid_argument("junk");
        } catch (const std::exception&) {
          throw silbench::InputError("--shard", "--shard", 0,
                                     "expected I/N, e.g. 0/4, got '" + shard + "'");
        }
      }
      const silbench::experiments::Experiment experiment =
          silbench::experiments::LoadExperiment(experiment_path);
      sweep_options.progress = tty;
      const silbench::experiments::SweepOutcome outcome =
          silbench::experiments::RunSweep(experiment, sweep_options, std::cerr);
      const auto& tm = outcome.timing;
      const double busy = tm.physics_s + tm.render_s + tm.perception_s;
      if (outcome.ran > 0 && busy > 0.0) {
        std::fprintf(stderr,
                     "ran %d cells in %.1f s: %lld frames, %.0f frames/s; worker time: physics "
                     "%.0f%%, render %.0f%%, perception %.0f%% (of %.1f s)\n",
                     outcome.ran, outcome.wall_s, static_cast<long long>(outcome.frames),
                     outcome.frames / std::max(outcome.wall_s, 1e-9), 100 * tm.physics_s / busy,
                     100 * tm.render_s / busy, 100 * tm.perception_s / busy, busy);
      }
      if (outcome.failed > 0) {
        std::cerr << "failed: " << outcome.failed
                  << " cell(s); run the same command again to retry them\n";
        return kExitFailure;
      }
      if (outcome.report_written) {
        std::cout << "report: " << sweep_options.out_dir << "/report.html (results.csv, "
                  << "regression.json, plots/)\n";
      } else {
        std::cout << "shard done; the report is written once every cell has finished\n";
      }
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
