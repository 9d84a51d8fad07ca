// The programs `--slurm` runs (sbatch, squeue, sacct, scontrol, scancel): found on PATH and run
// to their end with their output captured (core's RunCapturing, silbench/core/subprocess.h).
#include <cctype>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "silbench/core/subprocess.h"
#include "sweep/slurm_internal.h"

namespace silbench::experiments {

ProgramResult RunProgram(const std::vector<std::string>& argv) {
  // Like a command typed at the terminal: in our process group (a Ctrl-C reaches it too), not
  // killed with us, stdin /dev/null.
  SubprocessSpec spec;
  spec.argv = argv;
  spec.in = ChildStream::kNull;
  spec.own_process_group = false;
  spec.die_with_parent = false;
  CapturedRun run = RunCapturing(spec);
  ProgramResult r;
  r.status = run.exit_code;
  r.out = std::move(run.out);
  r.err = std::move(run.err);
  const std::string why = std::strerror(run.start.error);
  switch (run.start.step) {
    case StartStep::kNone:
    case StartStep::kNoCommand:
    case StartStep::kPipes:
    case StartStep::kWorkingDir:  // no working folder is asked for
      break;
    case StartStep::kFork:
      r.err = "fork: " + why;
      break;
    case StartStep::kExec:  // what the shell's 127 means, said as the program's own stderr
      r.status = 127;
      r.err = "cannot run " + argv[0] + ": " + why + "\n";
      break;
  }
  return r;
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

}  // namespace silbench::experiments
