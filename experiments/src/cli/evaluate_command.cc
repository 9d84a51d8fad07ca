// silbench evaluate: the scene's detector (and tracker) on a dataset split.
#include <iostream>
#include <sstream>

#include "cli/command.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/jobs/evaluate_job.h"

namespace silbench::cli {
namespace {

std::vector<double> ParseEdges(const std::string& text) {
  std::vector<double> edges;
  std::stringstream ss(text);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    try {
      std::size_t used = 0;
      edges.push_back(std::stod(cell, &used));
      if (used != cell.size()) throw std::invalid_argument("junk");
    } catch (const std::logic_error&) {
      throw InputError("--buckets", "--buckets", 0,
                       "expected comma-separated numbers, e.g. 0.25,0.5,0.75; got '" + text + "'");
    }
  }
  return edges;
}

class EvaluateCommand final : public Command {
 public:
  explicit EvaluateCommand(CLI::App* sub) {
    sub->add_option("DATASET", options_.dataset, "A folder written by `silbench dataset`")
        ->required();
    sub->add_option("--scene,--config", scene_,
                    "Scene file whose perception.detector and perception.tracker run, e.g.\n"
                    "scenes/tube_bench.yaml")
        ->required();
    sub->add_option("--set", overrides_,
                    "Override a scene value (repeatable), e.g.\n"
                    "--set perception.detector.kind=onnx");
    sub->add_option("--split", options_.split, "train, val or test")->default_val("val");
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty; written atomically)")
        ->required();
    sub->add_option("--buckets", buckets_,
                    "Visibility bucket edges inside (0, 1): AP and recall per bucket of the\n"
                    "truth's visible fraction")
        ->default_val("0.25,0.5,0.75");
    sub->add_flag("--no-tracking", no_tracking_,
                  "Skip the MOTChallenge sequences (detector metrics only)");
  }

  int Run(bool tty) override {
    options_.buckets = ParseEdges(buckets_);
    options_.tracking = !no_tracking_;
    options_.progress = tty;
    silbench::bench::SceneLoadOptions load;
    load.overrides = overrides_;
    experiments::RunEvaluateJob(silbench::bench::LoadScene(scene_, load), options_, std::cout);
    return 0;
  }

 private:
  experiments::EvaluateOptions options_;
  std::string scene_;
  std::vector<std::string> overrides_;
  std::string buckets_ = "0.25,0.5,0.75";
  bool no_tracking_ = false;
};

[[maybe_unused]] const bool kEvaluateRegistered = RegisterCommand(
    {55, "evaluate",
     "How good the scene's detector is on a dataset split, the COCO way: precision, recall,\n"
     "AP50, AP75 and AP50-95 (101-point interpolation, IoU 0.50:0.05:0.95, crowd and flagged\n"
     "objects ignored), also per visibility bucket; and the scene's tracker on the split's\n"
     "MOTChallenge sequences (MOTA, MOTP, IDF1, ID switches, HOTA with DetA/AssA/LocA, as\n"
     "TrackEval computes them). Writes metrics.json, detections_coco.json (COCO results, for\n"
     "pycocotools), pr.png, and mot/ (det.txt per sequence and the tracker's output).",
     [](CLI::App* sub) { return std::make_unique<EvaluateCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
