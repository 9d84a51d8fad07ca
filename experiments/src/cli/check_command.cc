// silbench check: the regression gate.
#include <iostream>

#include "cli/command.h"
#include "silbench/experiments/check/check_job.h"

namespace silbench::cli {
namespace {

class CheckCommand final : public Command {
 public:
  explicit CheckCommand(CLI::App* sub) {
    sub->add_option("TARGET", options_.target, "Experiment or scene file")->required();
    sub->add_option("--expect,-e", options_.expect, "Expectations file (YAML)")->required();
    sub->add_option("--out,-o", options_.out_dir,
                    "Output folder (must not exist or be empty): the run and check.json")
        ->required();
    sub->add_option("--junit", options_.junit,
                    "Also write JUnit XML here (one test case per metric and cell)");
    sub->add_flag("--update-baseline", options_.update_baseline,
                  "Write the current results as the expectations' baseline file (explicitly\n"
                  "replacing it), then check");
    sub->add_option("--jobs,-j", options_.jobs,
                    "Sweep and picking-bench workers (default: one per core)");
    sub->add_option("--set-file", options_.set_file,
                    "Scene overrides for the target from a file with a `set:` map (applied\n"
                    "before the expectations' own set), e.g. a calibrated.yaml")
        ->check(CLI::ExistingFile);
  }

  int Run(bool tty) override {
    options_.progress = tty;
    return experiments::RunCheck(options_, std::cout);
  }

 private:
  experiments::CheckOptions options_;
};

[[maybe_unused]] const bool kCheckRegistered = RegisterCommand(
    {70, "check",
     "A regression gate: run an experiment (sweep), a tube scene (run) or a litchi scene\n"
     "(picking), compare its metrics with an expectations file (bounds, or a baseline with\n"
     "tolerances; per cell or overall) and print a table. Writes DIR/check.json and, with\n"
     "--junit, JUnit XML. Exit 0: every expectation holds; 1: one fails; 2: bad input.\n"
     "The project's own: experiments/expectations/ (docs/commands/check.md).",
     [](CLI::App* sub) { return std::make_unique<CheckCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
