#include "silbench/core/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace silbench {
namespace {

namespace fs = std::filesystem;

void ClosePair(int fds[2]) {
  for (int i = 0; i < 2; ++i) {
    if (fds[i] >= 0) close(fds[i]);
    fds[i] = -1;
  }
}

void IgnoreSigpipe() {
  static std::once_flag once;
  std::call_once(once, [] { signal(SIGPIPE, SIG_IGN); });
}

// In the child: `fd` becomes stream `target`, open across exec.
void Redirect(int fd, int target) {
  if (fd == target) {
    fcntl(fd, F_SETFD, 0);
  } else {
    dup2(fd, target);
  }
}

// In the child: /dev/null becomes stream `target` (it stays ours when /dev/null cannot be opened).
void RedirectToNull(int target) {
  const int fd = open("/dev/null", target == 0 ? O_RDONLY : O_WRONLY);
  if (fd < 0 || fd == target) return;
  dup2(fd, target);
  close(fd);
}

// The child after fork: only async-signal-safe calls until exec. A failed step goes to `report`
// (the close-on-exec pipe the parent reads) as {step, errno}.
[[noreturn]] void RunChild(const SubprocessSpec& spec, char* const* args, const int child_ends[3],
                           pid_t parent, int report) {
  if (spec.own_process_group) setpgid(0, 0);
  if (spec.die_with_parent) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
  }
  signal(SIGPIPE, SIG_DFL);
  const ChildStream modes[3] = {spec.in, spec.out, spec.err};
  for (int s = 0; s < 3; ++s) {
    if (modes[s] == ChildStream::kPipe) Redirect(child_ends[s], s);
    if (modes[s] == ChildStream::kNull) RedirectToNull(s);
  }
  StartStep step = StartStep::kWorkingDir;
  if (spec.working_dir.empty() || chdir(spec.working_dir.c_str()) == 0) {
    execvp(args[0], args);
    step = StartStep::kExec;
  }
  const int codes[2] = {static_cast<int>(step), errno};
  (void)!write(report, codes, sizeof(codes));
  _exit(127);
}

}  // namespace

std::string StartFailureMessage(const SubprocessSpec& spec, const StartFailure& failure) {
  const std::string why = std::strerror(failure.error);
  switch (failure.step) {
    case StartStep::kNone:
      return "";
    case StartStep::kNoCommand:
      return "no command to start";
    case StartStep::kPipes:
      return "cannot make pipes: " + why;
    case StartStep::kFork:
      return "cannot fork: " + why;
    case StartStep::kWorkingDir:
      return "cannot enter the working folder '" + spec.working_dir + "': " + why;
    case StartStep::kExec:
      return "cannot start '" + spec.argv[0] + "': " + why;
  }
  return "";
}

Subprocess::Subprocess(const SubprocessSpec& spec) {
  const StartFailure failure = TryStart(spec);
  if (failure.step != StartStep::kNone) {
    throw std::runtime_error(StartFailureMessage(spec, failure));
  }
}

StartFailure Subprocess::TryStart(const SubprocessSpec& spec) {
  KillAndReap();
  exited_ = false;
  wait_status_ = 0;
  if (spec.argv.empty()) return {StartStep::kNoCommand, 0};
  if (spec.in == ChildStream::kPipe) IgnoreSigpipe();
  std::vector<char*> args;
  for (const std::string& a : spec.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // pipes[s]: stream s's pipe; the child reads stdin's [0] and writes the others' [1].
  int pipes[3][2] = {{-1, -1}, {-1, -1}, {-1, -1}}, report[2] = {-1, -1};
  const auto close_all = [&] {
    for (int(&p)[2] : pipes) ClosePair(p);
    ClosePair(report);
  };
  const ChildStream modes[3] = {spec.in, spec.out, spec.err};
  bool made = true;
  for (int s = 0; s < 3 && made; ++s) {
    if (modes[s] == ChildStream::kPipe) made = pipe2(pipes[s], O_CLOEXEC) == 0;
  }
  if (!made || pipe2(report, O_CLOEXEC) != 0) {
    const int e = errno;
    close_all();
    return {StartStep::kPipes, e};
  }
  const int child_ends[3] = {pipes[0][0], pipes[1][1], pipes[2][1]};
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) RunChild(spec, args.data(), child_ends, parent, report[1]);
  if (pid < 0) {
    const int e = errno;
    close_all();
    return {StartStep::kFork, e};
  }
  for (int s = 0; s < 3; ++s) {
    if (child_ends[s] >= 0) close(child_ends[s]);
  }
  close(report[1]);
  if (spec.own_process_group) setpgid(pid, pid);  // as the child does: no kill misses the group
  pid_ = pid;
  own_group_ = spec.own_process_group;
  fds_[0] = pipes[0][1], fds_[1] = pipes[1][0], fds_[2] = pipes[2][0];
  int codes[2] = {0, 0};
  ssize_t n;
  do {
    n = read(report[0], codes, sizeof(codes));
  } while (n < 0 && errno == EINTR);
  close(report[0]);
  if (n != static_cast<ssize_t>(sizeof(codes))) return {};  // exec closed the pipe: it runs
  Reap(true);
  for (int s = 0; s < 3; ++s) Close(s);
  pid_ = -1;
  exited_ = false;
  return {static_cast<StartStep>(codes[0]), codes[1]};
}

void Subprocess::Close(int stream) {
  if (fds_[stream] >= 0) close(fds_[stream]);
  fds_[stream] = -1;
}

bool Subprocess::Reap(bool block) {
  if (exited_ || pid_ < 0) return true;
  int status = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &status, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == pid_) {
    exited_ = true;
    wait_status_ = status;
  }
  return exited_ || r < 0;
}

int Subprocess::exit_code() const {
  return exited_ && WIFEXITED(wait_status_) ? WEXITSTATUS(wait_status_) : -1;
}

std::string Subprocess::ExitDescription() const {
  if (!exited_) return "still running";
  if (WIFEXITED(wait_status_)) {
    return "exited with code " + std::to_string(WEXITSTATUS(wait_status_));
  }
  if (WIFSIGNALED(wait_status_)) {
    const int sig = WTERMSIG(wait_status_);
    const char* name = strsignal(sig);
    return "killed by signal " + std::to_string(sig) + (name ? std::string(" (") + name + ")" : "");
  }
  return "ended";
}

void Subprocess::KillAndReap() {
  if (pid_ < 0) return;
  if (own_group_) kill(-pid_, SIGKILL);
  if (!exited_) kill(pid_, SIGKILL);
  Reap(true);
  for (int s = 0; s < 3; ++s) Close(s);
  pid_ = -1;
}

CapturedRun RunCapturing(SubprocessSpec spec) {
  if (spec.in == ChildStream::kPipe) spec.in = ChildStream::kNull;  // nothing is written to it
  spec.out = spec.err = ChildStream::kPipe;
  CapturedRun run;
  Subprocess child;
  run.start = child.TryStart(spec);
  if (run.start.step != StartStep::kNone) return run;
  pollfd fds[2] = {{child.stdout_fd(), POLLIN, 0}, {child.stderr_fd(), POLLIN, 0}};
  std::string* sinks[2] = {&run.out, &run.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        if (i == 0) {
          child.CloseStdout();
        } else {
          child.CloseStderr();
        }
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  child.Reap(true);
  run.exit_code = child.exit_code();
  return run;  // `child` goes: its group, where it has one, is killed, our pipe ends closed
}

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/" + name;
    if (access(p.c_str(), X_OK) == 0 && !fs::is_directory(p)) return p;
  }
  return "";
}

}  // namespace silbench
