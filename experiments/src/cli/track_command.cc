// silbench track: recorded detections through ByteTrack and the PTA.
#include <iostream>

#include "cli/command.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/jobs/track_job.h"

namespace silbench::cli {
namespace {

class TrackCommand final : public Command {
 public:
  explicit TrackCommand(CLI::App* sub) {
    sub->add_option("DETECTIONS", options_.detections, "det.txt or detections.csv")->required();
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_option("--scene,--config", scene_,
                    "Scene file with the perception.* and camera.* settings (default: the\n"
                    "built-in defaults, those of scenes/tube_bench.yaml)");
    sub->add_option("--set", overrides_, "Override a scene value (needs --scene)");
    sub->add_option("--gt", options_.gt,
                    "MOTChallenge gt.txt to score the tracks against (TrackEval's CLEAR,\n"
                    "Identity and HOTA; frames matched by number) -> tracking.json");
    sub->add_option("--frames", options_.frames,
                    "frames.csv of the run (default: the one beside detections.csv, if any)");
  }

  int Run(bool) override {
    silbench::bench::TubeBenchConfig config;
    if (!scene_.empty()) {
      silbench::bench::SceneLoadOptions load;
      load.overrides = overrides_;
      config = silbench::bench::LoadScene(scene_, load);
    } else if (!overrides_.empty()) {
      throw InputError("--set", "--set", 0, "needs --scene (the file it changes)");
    }
    experiments::RunTrackJob(config, options_, std::cout);
    return 0;
  }

 private:
  experiments::TrackJobOptions options_;
  std::string scene_;
  std::vector<std::string> overrides_;
};

[[maybe_unused]] const bool kTrackRegistered = RegisterCommand(
    {60, "track",
     "Replay recorded detections through ByteTrack and the PTA trigger (the tracker on its\n"
     "own): MOTChallenge det.txt (frame, -1, left, top, w, h, score, ...) or the\n"
     "detections.csv of `silbench run` (with its frames.csv beside it, the replay is exact).\n"
     "Tracker settings, trigger line, frame rate and image size come from the scene.\n"
     "Writes tracks.csv, events.csv and mot/track.txt (MOTChallenge tracker output); with\n"
     "--gt gt.txt also tracking.json (MOTA, MOTP, IDF1, IDSW, HOTA, DetA, AssA, LocA).",
     [](CLI::App* sub) { return std::make_unique<TrackCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
