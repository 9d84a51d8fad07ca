// silbench: the command-line entry point. Each subcommand is a cli/*_command.cc that registers
// itself (cli/command.h); this file parses, runs the one given and maps errors to exit codes:
// 0 success, 1 failure, 2 bad input.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/command.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/build_info.h"

int main(int argc, char** argv) {
  // Every frame allocates a few MB of images; keep freed blocks in the heap instead of
  // returning them to the kernel each time (page faults cost ~2 ms a frame otherwise).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{
      "SILBench: a simulation-in-the-loop test bench for agricultural-robot vision.\n"
      "Simulates the conveyor trigger bench (Bullet), renders its RGB-D camera (OSMesa) and\n"
      "scores the perception stack (detector -> ByteTrack -> PTA) against the laser beams;\n"
      "sweeps experiments, runs the litchi picking bench and writes labelled training data."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "silbench " + silbench::experiments::SilbenchVersion() + " (" +
                                        silbench::experiments::BuildGitCommit() + ")");
  auto commands = silbench::cli::AddCommands(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return silbench::cli::kExitBadInput;
  }

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  try {
    for (auto& [sub, command] : commands) {
      if (sub->parsed()) return command->Run(tty);
    }
  } catch (const silbench::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return silbench::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "failed: " << e.what() << "\n";
    return silbench::cli::kExitFailure;
  }
  return 0;
}
