// A child process started with fork and exec (POSIX/Linux), written once for every runner of an
// outside program: the device under test's client (perception/src/external/child_process.h
// streams frames to it) and the Slurm programs (experiments/src/sweep/slurm_programs.cc).
// Each of the child's stdin, stdout and stderr is a pipe to us, /dev/null or ours. The child may
// run in its own process group (killing the group ends whatever it started too) and get SIGKILL
// when we die (PR_SET_PDEATHSIG), so nothing it started outlives us. A program that cannot be
// started is reported by the start itself (the child tells us through a close-on-exec pipe), not
// left to show as exit code 127.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace silbench {

enum class ChildStream { kPipe, kNull, kInherit };  // a pipe to us, /dev/null, or ours

struct SubprocessSpec {
  std::vector<std::string> argv;  // argv[0] is looked up on PATH as execvp does
  std::string working_dir;        // "": ours
  ChildStream in = ChildStream::kPipe, out = ChildStream::kPipe, err = ChildStream::kPipe;
  bool own_process_group = true;
  bool die_with_parent = true;  // SIGKILL when the process that started it dies
};

// Where a start stopped; kNone: it started.
enum class StartStep { kNone, kNoCommand, kPipes, kFork, kWorkingDir, kExec };
struct StartFailure {
  StartStep step = StartStep::kNone;
  int error = 0;  // the errno of that step
};

// "no command to start", "cannot make pipes: E", "cannot fork: E", "cannot enter the working
// folder 'DIR': E" or "cannot start 'PROGRAM': E" (E: strerror); "" for kNone.
std::string StartFailureMessage(const SubprocessSpec& spec, const StartFailure& failure);

class Subprocess {
 public:
  Subprocess() = default;  // runs nothing until TryStart
  // Starts `spec`; throws std::runtime_error with StartFailureMessage when it cannot start.
  explicit Subprocess(const SubprocessSpec& spec);
  ~Subprocess() { KillAndReap(); }
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  // Starts `spec` (this runs nothing yet), or says why it could not: then nothing runs, no pipe
  // is open and a child that failed to exec has been reaped. Our ends of the pipes are blocking
  // and close-on-exec. A stdin pipe makes this process ignore SIGPIPE from then on (a write to
  // a child that died fails with EPIPE instead of killing us); the child starts with SIGPIPE at
  // its default.
  StartFailure TryStart(const SubprocessSpec& spec);

  pid_t pid() const { return pid_; }  // -1: not started, or killed and reaped
  // Our ends of the pipes asked for; -1 for the other streams and once closed.
  int stdin_fd() const { return fds_[0]; }
  int stdout_fd() const { return fds_[1]; }
  int stderr_fd() const { return fds_[2]; }
  void CloseStdin() { Close(0); }
  void CloseStdout() { Close(1); }
  void CloseStderr() { Close(2); }

  // Collects the child's exit if it has ended (waiting for it when `block`). True once reaped,
  // when nothing runs, or when waitpid fails.
  bool Reap(bool block);
  bool exited() const { return exited_; }
  int exit_code() const;  // its exit status; -1 when not reaped or ended by a signal
  // "exited with code N", "killed by signal N (name)", "ended", or "still running" (not reaped).
  std::string ExitDescription() const;
  // SIGKILL to its process group when it has its own (whatever it started goes too) and to it
  // while not reaped; then reaps it and closes our pipe ends. The exit stays readable.
  void KillAndReap();

 private:
  void Close(int stream);

  pid_t pid_ = -1;
  int fds_[3] = {-1, -1, -1};  // stdin, stdout, stderr
  bool own_group_ = false;
  bool exited_ = false;
  int wait_status_ = 0;
};

// A program run to its end with its stdout and stderr captured.
struct CapturedRun {
  StartFailure start;  // step kNone: it ran
  int exit_code = -1;  // -1: not started, or ended by a signal
  std::string out, err;
};

// Runs `spec` (its out and err made pipes) until it has closed both and exited; no timeout.
CapturedRun RunCapturing(SubprocessSpec spec);

// `name`'s full path on PATH (an executable that is not a folder; an empty entry is "."), or ""
// when it is not there.
std::string FindOnPath(const std::string& name);

}  // namespace silbench
