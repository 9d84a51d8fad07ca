// silbench render: camera frames with ground truth.
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/experiments/jobs/render_job.h"

namespace silbench::cli {
namespace {

class RenderCommand final : public Command {
 public:
  explicit RenderCommand(CLI::App* sub) {
    scene_.AddTo(sub);
    sub->add_option("--frames,-n", options_.frames, "Number of frames to render (1..1000000)")
        ->default_val(30);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
  }

  int Run(bool tty) override {
    options_.progress = tty;
    experiments::RunRenderJob(silbench::bench::LoadScene(scene_.scene, scene_.LoadOptions()),
                              options_, std::cout);
    return 0;
  }

 private:
  SceneArgs scene_;
  experiments::RenderJobOptions options_;
};

[[maybe_unused]] const bool kRenderRegistered = RegisterCommand(
    {10, "render",
     "Simulate a scene and write N camera frames with ground truth.\n"
     "Per frame: frame_NNNNNN_rgb.png (RGB8), frame_NNNNNN_depth.png (uint16 mm,\n"
     "0 = invalid), frame_NNNNNN_ids.png (uint16 instance ids, 0 = background) and\n"
     "frame_NNNNNN.json (time_ns, intrinsics, X_WC, objects). Also beams.csv,\n"
     "laser.csv, targets.csv, trajectory.csv and run.json.",
     [](CLI::App* sub) { return std::make_unique<RenderCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
