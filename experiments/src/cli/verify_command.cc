// silbench verify: a dataset folder against its manifest.
#include <iostream>

#include "cli/command.h"
#include "silbench/experiments/dataset/dataset.h"

namespace silbench::cli {
namespace {

class VerifyCommand final : public Command {
 public:
  explicit VerifyCommand(CLI::App* sub) {
    sub->add_option("DIR", dir_, "Dataset folder written by silbench dataset")->required();
  }

  int Run(bool) override {
    const int bad = experiments::VerifyDataset(dir_, std::cout);
    if (bad > 0) {
      std::cout << bad << " file(s) do not match " << dir_ << "/manifest.json\n";
      return kExitFailure;
    }
    std::cout << "all files match " << dir_ << "/manifest.json\n";
    return 0;
  }

 private:
  std::string dir_;
};

[[maybe_unused]] const bool kVerifyRegistered = RegisterCommand(
    {80, "verify",
     "Check a dataset folder against its manifest.json: every file's SHA-256, nothing\n"
     "missing, nothing added. Exit 0 when all match, 1 when any does not.",
     [](CLI::App* sub) { return std::make_unique<VerifyCommand>(sub); }});

}  // namespace
}  // namespace silbench::cli
