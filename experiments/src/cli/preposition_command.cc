// silbench preposition: the large-FOV pre-positioning of many clusters on an orchard tree.
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/experiments/jobs/preposition_job.h"
#include "silbench/io/output_dir.h"

namespace silbench::cli {
namespace {

class PrepositionCommand final : public Command {
 public:
  explicit PrepositionCommand(CLI::App* sub) {
    scene_.AddTo(sub, "scenes/litchi_orchard.yaml",
                 "--set orchard.clusters=4 --set stereo.position=[0,-1.0,1.4]");
    sub->add_option("--views,-n", options_.views,
                    "Views (1..10000): each a seeded tree with its clusters")
        ->default_val(5);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_flag("--images", options_.images,
                  "Also write images/view_NNN.png: the left image with the true cluster boxes,\n"
                  "the detections, the pairs and their measured and true distances");
  }

  int Run(bool tty) override {
    const silbench::bench::LitchiBenchConfig config =
        silbench::bench::LoadLitchiScene(scene_.scene, scene_.LoadOptions());
    io::CheckOutputDirUsable(options_.out_dir);
    options_.progress = tty;
    const auto rows = experiments::RunPrepositionJob(config, options_, std::cout);
    std::cout << experiments::PrepositionSummaryJson(config, rows);
    return 0;
  }

 private:
  SceneArgs scene_;
  experiments::PrepositionJobOptions options_;
};

[[maybe_unused]] const bool kPrepositionRegistered = RegisterCommand(
    {41, "preposition",
     "The large-FOV pre-positioning of litchi clusters (stereo at 2.5-3 m): each view is a\n"
     "seeded orchard tree whose clusters settle under gravity; the cluster detector runs on both\n"
     "images, the boxes are paired along the rows (IoU >= 0.2, order consistency, sub-pixel\n"
     "parabola) and triangulated, and each cluster's distance is scored against the truth;\n"
     "the RGB-D camera (1.0-3.2 m over the views) locates the tree's fruits one by one.\n"
     "Writes clusters.csv (one row per cluster per view), fruits.csv, summary.json, table3.md\n"
     "(the paper's Table 3: measured vs true distance, absolute and relative error) and, with\n"
     "--images, images/view_NNN.png.",
     [](CLI::App* sub) { return std::make_unique<PrepositionCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
