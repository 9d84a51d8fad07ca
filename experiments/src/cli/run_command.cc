// silbench run: one closed-loop run of the trigger bench.
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/jobs/run_job.h"

namespace silbench::cli {
namespace {

class RunCommand final : public Command {
 public:
  explicit RunCommand(CLI::App* sub) : sub_(sub) {
    scene_.AddTo(sub);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_option("--targets,-t", targets_,
                    "Number of tubes to pass (replaces targets.count; 1..100000)");
    sub->add_flag("--video", options_.video,
                  "Also write video/frame_NNNNNN.png: each frame with detections, track ids,\n"
                  "the trigger line (red while the PTA output is high) and the time");
  }

  int Run(bool tty) override {
    std::vector<std::string> extra;
    const bool counted = sub_->count("--targets") > 0;
    if (counted) {
      if (targets_ < 1 || targets_ > 100000) {
        throw InputError("--targets", "--targets", 0,
                         "must be in [1, 100000], got " + std::to_string(targets_));
      }
      extra.push_back("targets.count=" + std::to_string(targets_));
    }
    const silbench::bench::TubeBenchConfig config =
        silbench::bench::LoadScene(scene_.scene, scene_.LoadOptions(extra));
    if (counted && !config.rig.world.targets.list.empty()) {
      throw InputError(
          "--targets", "--targets", 0,
          "the scene lists its targets (targets.list); --targets needs a counted scene");
    }
    options_.progress = tty;
    experiments::RunBenchJob(config, options_, std::cout);
    return 0;
  }

 private:
  CLI::App* sub_;
  SceneArgs scene_;
  experiments::RunJobOptions options_;
  int targets_ = 0;
};

[[maybe_unused]] const bool kRunRegistered = RegisterCommand(
    {20, "run",
     "Run the closed loop: the bench's frames through the perception stack on an emulated\n"
     "edge device, scored against the laser beams (calibration passes first).\n"
     "Writes summary.json (ptrig, triggered, total, err_mean_m, err_std_m, t_mean_s, ...,\n"
     "and the tracker against the ground truth: mota, idf1, hota, ...), targets.csv (one row\n"
     "per target), trace.csv (time_ns, laser, pta, belt speed), trace.png (the two signals,\n"
     "Fig. 11 style), tracks.csv, detections.csv, frames.csv, events.csv (replay\n"
     "detections.csv with `silbench track`) and mot/ (the run as a TrackEval benchmark).\n"
     "The detector is the scene's perception.detector: --set perception.detector.kind=onnx\n"
     "runs the shipped YOLO-style model, ...model=FILE.onnx your own.\n"
     "Your own stack, in any language, as the device under test: perception.stack: external\n"
     "starts perception.external.command and streams it the frames (docs/dut_protocol.md;\n"
     "scenes/tube_bench_external*.yaml). A faulty client stops the run with the frame and\n"
     "the cause; what it had put out is left in OUT.incomplete/, never in OUT.",
     [](CLI::App* sub) { return std::make_unique<RunCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
