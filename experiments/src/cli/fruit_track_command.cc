// silbench fruit-track: ByteTrack following litchi fruits past an orchard tree (the YOLACT
// paper's tracking evaluation, Tables 3 and 4).
#include <iostream>

#include "cli/command.h"
#include "cli/scene_args.h"
#include "silbench/experiments/jobs/fruit_track_job.h"
#include "silbench/io/output_dir.h"

namespace silbench::cli {
namespace {

class FruitTrackCommand final : public Command {
 public:
  explicit FruitTrackCommand(CLI::App* sub) {
    scene_.AddTo(sub, "scenes/litchi_orchard.yaml",
                 "--set fruit_track.speed=0.3 --set fruit_track.detector.error_model.miss=0.1");
    sub->add_option("--sequences,-n", options_.sequences,
                    "Sequences (1..1000): each a seeded tree, its clusters swaying, the camera\n"
                    "driving past it")
        ->default_val(3);
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_flag("--images", options_.images,
                  "Also write images/seq_NNN/frame_FFFF.png: every frame with the true fruit\n"
                  "boxes (white; grey: too little visible to count) and ByteTrack's tracks\n"
                  "(coloured by id)");
  }

  int Run(bool tty) override {
    const silbench::bench::LitchiBenchConfig config =
        silbench::bench::LoadLitchiScene(scene_.scene, scene_.LoadOptions());
    io::CheckOutputDirUsable(options_.out_dir);
    options_.progress = tty;
    const auto result = experiments::RunFruitTrackJob(config, options_, std::cout);
    std::cout << experiments::FruitTrackSummaryJson(config, result);
    return 0;
  }

 private:
  SceneArgs scene_;
  experiments::FruitTrackJobOptions options_;
};

[[maybe_unused]] const bool kFruitTrackRegistered = RegisterCommand(
    {42, "fruit-track",
     "ByteTrack following litchi fruits (the YOLACT fault-tolerance paper's tracking\n"
     "evaluation): each sequence is a seeded orchard tree whose clusters settle and then sway\n"
     "in a breeze, the RGB-D camera driving along the row in front of it; the fruit detector\n"
     "(ripe and half-mature; classical or ONNX) runs on every frame. Scored against every\n"
     "fruit's visible box (TrackEval's CLEAR, IDF1, HOTA). Writes table3.md (IDF1 and MOTA of\n"
     "ByteTrack and a SORT-like tracker against the score threshold), table4.md (MOTA, MOTP,\n"
     "MT, ML for ripe and half-mature fruit), summary.json, thresholds.csv, sequences.csv,\n"
     "table3.png and mot/ (MOTChallenge files TrackEval reads).",
     [](CLI::App* sub) { return std::make_unique<FruitTrackCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
