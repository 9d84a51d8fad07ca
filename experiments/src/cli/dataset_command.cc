// silbench dataset: labelled synthetic training images.
#include <cstdio>
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/experiments/dataset/dataset.h"

namespace silbench::cli {
namespace {

class DatasetCommand final : public Command {
 public:
  explicit DatasetCommand(CLI::App* sub) {
    scene_.AddTo(sub, "scenes/tube_bench.yaml",
                 "--set dataset.augment.mode=expand --set dataset.randomize.occluders.max=0");
    sub->add_option("--images,-n", options_.images, "Images to write (1..1000000)")
        ->default_val(100);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_option("--split", split_, "train,val,test fractions, assigned per sequence / cluster")
        ->default_val("0.8,0.1,0.1");
    sub->add_option("--jobs,-j", options_.jobs,
                    "Worker processes (1..256; default: one per core); the files do not\n"
                    "depend on it");
  }

  int Run(bool tty) override {
    const std::optional<std::uint64_t> seed = scene_.Seed();
    options_.split = experiments::ParseSplit(split_);
    // --set-file's entries first, then --set (as every scene command applies them).
    const experiments::DatasetScene scene =
        experiments::LoadDatasetScene(scene_.scene, scene_.LoadOptions().overrides, seed);
    options_.progress = tty;
    const auto outcome = experiments::RunDataset(scene, options_, std::cerr);
    const char* unit = scene.litchi ? (outcome.units == 1 ? "cluster" : "clusters")
                                    : (outcome.units == 1 ? "sequence" : "sequences");
    std::printf("wrote %d images (%d labels) in %d %s to %s: %.1f s, %.1f images/s\n",
                outcome.images, outcome.labels, outcome.units, unit, options_.out_dir.c_str(),
                outcome.wall_s, outcome.images / std::max(outcome.wall_s, 1e-9));
    return 0;
  }

 private:
  SceneArgs scene_;
  std::string split_ = "0.8,0.1,0.1";
  experiments::DatasetOptions options_;
};

[[maybe_unused]] const bool kDatasetRegistered = RegisterCommand(
    {50, "dataset",
     "Generate labelled synthetic training images from either bench (tube: class tube;\n"
     "litchi: fruit and cluster, optionally stem), with domain randomisation and the trunk\n"
     "paper's augmentations (the scene's dataset: section; docs/commands/dataset.md).\n"
     "Writes the YOLO/Ultralytics layout (images/, labels/, data.yaml), masks/ (uint16\n"
     "instance ids), depth/ (uint16 mm), annotations/instances_SPLIT.json (COCO, RLE masks),\n"
     "meta/NAME.json (intrinsics, X_WC, visibility, randomisation used), MOTChallenge\n"
     "sequences under mot/ (tube bench) and manifest.json (SHA-256 of every file).",
     [](CLI::App* sub) { return std::make_unique<DatasetCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
