// silbench picking: the litchi picking bench.
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/experiments/formats/litchi_formats.h"
#include "silbench/experiments/jobs/picking_job.h"
#include "silbench/io/output_dir.h"

namespace silbench::cli {
namespace {

class PickingCommand final : public Command {
 public:
  explicit PickingCommand(CLI::App* sub) {
    scene_.AddTo(sub, "scenes/litchi_bench.yaml",
                 "--set picking.roi_height=0.6 --set cluster.fruits_max=8");
    sub->add_option("--clusters,-n", options_.clusters, "Clusters (1..100000)")->default_val(10);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_option("--method", options_.method,
                    "kmeans_harris, midline, normals (the instance-mask method), both (the first\n"
                    "two) or all")
        ->default_val("all");
    sub->add_option("--jobs,-j", options_.jobs,
                    "Worker processes (1..256; 0, the default: one per core); the files do not\n"
                    "depend on it")
        ->default_val(0);
    sub->add_flag("--images", options_.images,
                  "Also write images/cluster_NNN.png: the left image with the ROI, corners,\n"
                  "the Hough line, P (method and mid-line) and the true P'");
  }

  int Run(bool tty) override {
    const silbench::bench::LitchiBenchConfig config =
        silbench::bench::LoadLitchiScene(scene_.scene, scene_.LoadOptions());
    io::CheckOutputDirUsable(options_.out_dir);
    options_.progress = tty;
    const auto rows = experiments::RunPickingJob(config, options_, std::cout);
    std::cout << experiments::PickingSummaryJson(config, rows);
    return 0;
  }

 private:
  SceneArgs scene_;
  experiments::PickingJobOptions options_;
};

[[maybe_unused]] const bool kPickingRegistered = RegisterCommand(
    {40, "picking",
     "The litchi picking bench: N seeded clusters settle under gravity, the stereo rig and the\n"
     "RGB-D camera see them, and the picking-point methods are scored against the true picking\n"
     "point P'; the fruits are located one by one on the RGB-D image. Writes clusters.csv (one\n"
     "row per cluster and method), fruits.csv (one row per true fruit), summary.json (success\n"
     "within R1 and R2, picked by the fault-tolerant first or second cut, stereo matching\n"
     "rate, 2D, 3D and RGB-D errors per method, the fruit localisation) and, with --images,\n"
     "images/cluster_NNN.png.",
     [](CLI::App* sub) { return std::make_unique<PickingCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
