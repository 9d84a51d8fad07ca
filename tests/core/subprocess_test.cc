// core/subprocess.h: a program's output captured and its exit described, a program that cannot
// start named in the error, and killing the process group ending what the child started.
#include "silbench/core/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace silbench {
namespace {

SubprocessSpec Spec(std::vector<std::string> argv) {
  SubprocessSpec spec;
  spec.argv = std::move(argv);
  return spec;
}

// What starting `spec` throws ("" when it starts).
std::string StartError(const SubprocessSpec& spec) {
  try {
    Subprocess child(spec);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Alive: it exists and is not a zombie (a killed orphan waits for init to reap it).
bool Alive(pid_t pid) {
  if (kill(pid, 0) != 0) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  const std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');  // "PID (NAME) STATE ..."
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z';
}

TEST(SubprocessTest, CapturesStdoutAndStderrAndDescribesTheExit) {
  const std::vector<std::string> argv = {"/bin/sh", "-c", "echo x; echo y >&2; exit 3"};
  const CapturedRun run = RunCapturing(Spec(argv));
  EXPECT_EQ(run.start.step, StartStep::kNone);
  EXPECT_EQ(run.out, "x\n");
  EXPECT_EQ(run.err, "y\n");
  EXPECT_EQ(run.exit_code, 3);

  Subprocess child(Spec(argv));
  EXPECT_EQ(child.ExitDescription(), "still running");
  EXPECT_TRUE(child.Reap(true));
  EXPECT_EQ(child.ExitDescription(), "exited with code 3");
  EXPECT_EQ(child.exit_code(), 3);
}

TEST(SubprocessTest, AProgramThatCannotStartIsNamed) {
  EXPECT_EQ(StartError(Spec({"/nonexistent/program", "--flag"})),
            "cannot start '/nonexistent/program': No such file or directory");
  SubprocessSpec in_missing_folder = Spec({"/bin/true"});
  in_missing_folder.working_dir = "/nonexistent/folder";
  EXPECT_EQ(StartError(in_missing_folder),
            "cannot enter the working folder '/nonexistent/folder': No such file or directory");
  EXPECT_EQ(StartError(Spec({})), "no command to start");
  // The helper says so as a value, with nothing left running.
  const CapturedRun run = RunCapturing(Spec({"/nonexistent/program"}));
  EXPECT_EQ(run.start.step, StartStep::kExec);
  EXPECT_EQ(run.start.error, ENOENT);
  EXPECT_EQ(run.exit_code, -1);
}

TEST(SubprocessTest, KillingTheGroupEndsWhatTheChildStarted) {
  SubprocessSpec spec = Spec({"/bin/sh", "-c", "sleep 30 & echo $!; wait"});
  spec.in = ChildStream::kNull;
  spec.err = ChildStream::kInherit;
  Subprocess child(spec);
  std::string line;
  char c;
  while (read(child.stdout_fd(), &c, 1) == 1 && c != '\n') line += c;
  const pid_t grandchild = static_cast<pid_t>(std::stol(line));
  ASSERT_TRUE(Alive(grandchild));
  EXPECT_FALSE(child.Reap(false));  // the shell waits for its sleep

  child.KillAndReap();
  EXPECT_EQ(child.pid(), -1);
  EXPECT_EQ(child.stdout_fd(), -1);
  EXPECT_EQ(child.ExitDescription(), "killed by signal 9 (Killed)");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (Alive(grandchild) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(Alive(grandchild)) << "sleep " << grandchild << " outlived its group";
}

}  // namespace
}  // namespace silbench
