// The `silbench` subcommands: each lives in its own file (cli/*_command.cc), adds its options to
// the CLI11 parser and registers itself here with a rank (its place in --help); main.cc parses
// the command line and runs the one given. Exit codes: 0 success, 1 failure, 2 bad input.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

namespace silbench::cli {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

class Command {
 public:
  virtual ~Command() = default;
  // Runs after a successful parse; returns the exit code. `tty`: stderr is a terminal (progress
  // lines). InputError and other exceptions are reported by main.
  virtual int Run(bool tty) = 0;
};

// Adds the subcommand's options to `sub` and returns the object that holds and runs them.
using CommandFactory = std::function<std::unique_ptr<Command>(CLI::App* sub)>;

struct CommandSpec {
  int rank;  // order in --help
  std::string name;
  std::string description;
  CommandFactory make;
};

// Registers a subcommand (at static initialisation, from the command's own file).
bool RegisterCommand(CommandSpec spec);

// Adds every registered subcommand to `app`, in rank order; the commands are returned in the
// same order as their CLI11 subcommands.
std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> AddCommands(CLI::App* app);

}  // namespace silbench::cli
