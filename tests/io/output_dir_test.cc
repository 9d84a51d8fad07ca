// Output folders (io/output_dir.h): what a killed run left is cleaned up by the next one, and a
// folder that cannot take the output is refused before any work starts.
#include "silbench/io/output_dir.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "silbench/core/errors.h"
#include "test_util.h"

namespace silbench::io {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ScratchDir;

// The pid of a process that has exited (and been reaped), so no process has it for a while.
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(OutputDirTest, StagingOfKilledRunsIsRemovedAndLiveOnesKept) {
  const std::string base = ScratchDir("output_dir_stale");
  const std::string target = base + "/out";
  const std::string dead = target + ".partial-" + std::to_string(DeadPid());
  const std::string live = target + ".partial-1";  // init: always running
  const std::string other = base + "/outer.partial-99999999";
  for (const std::string& d : {dead, live, other}) {
    fs::create_directories(d);
    std::ofstream(d + "/frame.png") << "x";
  }
  {
    StagedOutputDir out(target);
    out.WriteText("a.txt", "a");
    out.Commit();
  }
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));  // another target's name
  EXPECT_EQ(ReadFile(target + "/a.txt"), "a");
  for (const auto& e : fs::directory_iterator(base)) {
    EXPECT_EQ(e.path().string().find("-check"), std::string::npos) << e.path();
  }
}

TEST(OutputDirTest, AFolderThatCannotTakeTheOutputIsRefusedFirst) {
  // /proc takes no new folders, even for root.
  EXPECT_THROW(CheckOutputDirUsable("/proc/silbench_out"), InputError);
  const std::string base = ScratchDir("output_dir_refused");
  std::ofstream(base + "/file") << "x";
  EXPECT_THROW(CheckOutputDirUsable(base + "/file"), InputError);
  // A file where a parent folder should be.
  EXPECT_THROW(CheckOutputDirUsable(base + "/file/out"), InputError);
  fs::create_directories(base + "/full");
  std::ofstream(base + "/full/x") << "x";
  EXPECT_THROW(CheckOutputDirUsable(base + "/full"), InputError);
  EXPECT_NO_THROW(CheckOutputDirUsable(base + "/new"));
  EXPECT_FALSE(fs::exists(base + "/new"));
}

// `--out out/run1` in a fresh clone: the missing parents are made, the folder itself is not.
TEST(OutputDirTest, MissingParentFoldersAreCreated) {
  const std::string base = ScratchDir("output_dir_parents");
  EXPECT_NO_THROW(CheckOutputDirUsable(base + "/a/b/out"));
  EXPECT_TRUE(fs::is_directory(base + "/a/b"));
  EXPECT_FALSE(fs::exists(base + "/a/b/out"));
  {
    StagedOutputDir out(base + "/c/d/out");
    out.WriteText("x.txt", "x");
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(base + "/c/d/out/x.txt"));
}

}  // namespace
}  // namespace silbench::io
