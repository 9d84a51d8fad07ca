#include "cli/command.h"

#include <algorithm>
#include <vector>

namespace silbench::cli {
namespace {

std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> specs;  // filled during static initialisation only
  return specs;
}

}  // namespace

bool RegisterCommand(CommandSpec spec) {
  Registry().push_back(std::move(spec));
  return true;
}

std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> AddCommands(CLI::App* app) {
  std::vector<CommandSpec> specs = Registry();
  std::sort(specs.begin(), specs.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.rank < b.rank; });
  std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> out;
  for (const CommandSpec& s : specs) {
    CLI::App* sub = app->add_subcommand(s.name, s.description);
    out.emplace_back(sub, s.make(sub));
  }
  return out;
}

}  // namespace silbench::cli
