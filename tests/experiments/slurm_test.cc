// `silbench sweep --slurm` without a cluster: the scripts of --dry-run, run by hand as Slurm
// would run them, give the local sweep's bytes; a merge with cells missing names them with their
// array task's state and writes no report; submitting again covers only the missing cells; the
// submission order and dependency (stand-ins for sbatch, squeue, sacct and scancel:
// tests/data/fake_slurm); and the refusals. The same against a real Slurm:
// tests/slurm/slurm_sweep_test.sh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kTiny = SourceDir() + "/tests/data/sweeps/tiny.yaml";
const std::string kFakeSlurm = SourceDir() + "/tests/data/fake_slurm";

int Shell(const std::string& command, std::string* output = nullptr) {
  return silbench::testing::RunCapturing(command, "slurm_last_" + std::to_string(::getpid()),
                                         output);
}

// silbench sweep with the fake Slurm tools first on PATH, their state in `fake`.
int FakeSlurmSweep(const std::string& fake, const std::string& args, std::string* output) {
  return Shell("FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm + ":/usr/bin:/bin " + SILBENCH_CLI +
                   " sweep " + args,
               output);
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file under `dir` but slurm/ (relative path -> bytes).
std::map<std::string, std::string> Results(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (e.is_regular_file() && rel.rfind("slurm/", 0) != 0) files[rel] = Read(e.path().string());
  }
  return files;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Runs array task `task` of a submission's array.sbatch as Slurm would (its environment).
int RunTask(const std::string& fake, const fs::path& sub, int task, std::string* log) {
  return Shell("FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm +
                   ":/usr/bin:/bin SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                   " SLURM_CPUS_PER_TASK=1 bash " + (sub / "array.sbatch").string(),
               log);
}

TEST(SlurmTest, DryRunScriptsRunAsSlurmWouldGiveTheLocalSweepsBytes) {
  const std::string scratch = ScratchDir("slurm_dry_run");
  const std::string fake = scratch + "/fake";
  fs::create_directories(fake);
  std::string log;
  ASSERT_EQ(
      Shell(std::string(SILBENCH_CLI) + " sweep " + kTiny + " --out " + scratch + "/local --jobs 2",
            &log),
      0)
      << log;

  const std::string out = scratch + "/cluster";
  const std::string submit =
      kTiny + " --out " + out +
      " --slurm --dry-run --slurm-opt partition=lab "
      "--slurm-opt cpus-per-task=2 --slurm-setup 'echo setup ran $UNSET_HERE'";
  ASSERT_EQ(FakeSlurmSweep(fake, submit + " --array-size 4", &log), 0) << log;
  EXPECT_NE(log.find("9 of 9 cells on 4 array tasks"), std::string::npos) << log;
  EXPECT_NE(log.find("sbatch --dependency=afterany:$id"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(fake + "/log")) << "--dry-run submitted something";
  const fs::path sub1 = fs::path(out) / "slurm" / "submit-1";
  EXPECT_EQ(Read((sub1 / "cells.txt").string()), "0,4,8\n1,5\n2,6\n3,7\n");
  const std::string array = Read((sub1 / "array.sbatch").string());
  const std::string merge = Read((sub1 / "merge.sbatch").string());
  EXPECT_NE(array.find("#SBATCH --array=0-3\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --partition=lab\n"), std::string::npos) << array;
  EXPECT_EQ(Count(array, "--cpus-per-task"), 1u) << array;
  EXPECT_NE(array.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --output=" + (sub1 / "task-%a.out").string()), std::string::npos);
  EXPECT_NE(merge.find("#SBATCH --partition=lab\n"), std::string::npos) << merge;
  EXPECT_NE(merge.find("#SBATCH --cpus-per-task=1\n"), std::string::npos) << merge;
  EXPECT_EQ(Count(merge, "--cpus-per-task"), 1u) << merge;

  // Three of the four tasks run; the merge names the fourth's cells and writes no report.
  for (int t = 0; t < 3; ++t) {
    ASSERT_EQ(RunTask(fake, sub1, t, &log), 0) << log;
    EXPECT_NE(log.find("setup ran"), std::string::npos) << log;
    EXPECT_NE(log.find("cells done"), std::string::npos) << log;
  }
  EXPECT_FALSE(fs::exists(out + "/report.html"));
  // A task with no line in cells.txt (an --array edited by hand) runs nothing.
  EXPECT_EQ(RunTask(fake, sub1, 4, &log), 1) << log;
  EXPECT_NE(log.find("array task 4 has no line in cells.txt"), std::string::npos) << log;
  EXPECT_EQ(Shell("FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm + ":/usr/bin:/bin bash " +
                      (sub1 / "merge.sbatch").string() + " 41",
                  &log),
            1)
      << log;
  for (const char* cell : {"cell 3 (", "cell 7 ("}) EXPECT_NE(log.find(cell), std::string::npos);
  EXPECT_EQ(Count(log, "is missing: array task 3 (job 41_3): CANCELLED by 0, exit 0:15; log " +
                           (sub1 / "task-3.out").string()),
            2u)
      << log;
  EXPECT_NE(log.find("2 of 9 cells are missing"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out + "/report.html"));

  // Submitting again covers the missing cells only, one task each.
  ASSERT_EQ(FakeSlurmSweep(fake, submit, &log), 0) << log;
  EXPECT_NE(log.find("2 of 9 cells on 2 array tasks"), std::string::npos) << log;
  const fs::path sub2 = fs::path(out) / "slurm" / "submit-2";
  EXPECT_EQ(Read((sub2 / "cells.txt").string()), "3\n7\n");
  for (int t = 0; t < 2; ++t) ASSERT_EQ(RunTask(fake, sub2, t, &log), 0) << log;
  // A cell whose task ended well but which the merge cannot see yet (NFS attribute caching)
  // is looked for again: here it arrives three seconds late.
  const std::string late = "targets.tube.diameter=0.10__belt.speed=0.7";  // cell 7
  fs::rename(fs::path(out) / "cells" / late, fs::path(scratch) / late);
  std::ofstream(fake + "/state") << "COMPLETED|0:0\n";
  ASSERT_EQ(Shell("(sleep 3; mv " + scratch + "/" + late + " " + out +
                      "/cells/) & FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm +
                      ":/usr/bin:/bin bash " + (sub2 / "merge.sbatch").string() + " 42",
                  &log),
            0)
      << log;
  EXPECT_NE(log.find("merged 9 cells"), std::string::npos) << log;

  const auto local = Results(scratch + "/local"), cluster = Results(out);
  ASSERT_EQ(local.size(), cluster.size());
  for (const auto& [name, bytes] : local) {
    ASSERT_TRUE(cluster.count(name)) << name;
    EXPECT_TRUE(cluster.at(name) == bytes) << name << " differs";
  }
  EXPECT_EQ(Read(out + "/MANIFEST.sha256").find("slurm/"), std::string::npos);

  // Nothing left to run: nothing is written, nothing submitted.
  ASSERT_EQ(FakeSlurmSweep(fake, submit, &log), 0) << log;
  EXPECT_NE(log.find("nothing to submit"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(fs::path(out) / "slurm" / "submit-3"));
}

TEST(SlurmTest, SubmitsTheArrayThenItsMergeAndRefusesWhileTheyRun) {
  const std::string scratch = ScratchDir("slurm_submit");
  const std::string fake = scratch + "/fake";
  fs::create_directories(fake);
  const std::string out = scratch + "/out";
  std::string log;
  ASSERT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " --slurm --array-size 3", &log), 0)
      << log;
  const fs::path sub = fs::path(out) / "slurm" / "submit-1";
  EXPECT_EQ(Read(fake + "/log"), "sbatch --parsable " + (sub / "array.sbatch").string() + "\n" +
                                     "sbatch --parsable --dependency=afterany:101 " +
                                     (sub / "merge.sbatch").string() + " 101\n");
  EXPECT_NE(log.find("9 of 9 cells as array job 101 (3 tasks, 1 CPU(s) each) and merge job 102"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("squeue -j 101,102"), std::string::npos) << log;
  const std::string jobs = Read((sub / "jobs.json").string());
  EXPECT_NE(jobs.find("\"array_job\": \"101\""), std::string::npos) << jobs;
  EXPECT_NE(jobs.find("\"merge_job\": \"102\""), std::string::npos) << jobs;

  // While the jobs are queued, another submission would run their cells twice: refused.
  std::ofstream(fake + "/queue") << "101_[0-2] PENDING\n102 PENDING\n";
  EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " --slurm", &log), 2) << log;
  EXPECT_NE(log.find("submit-1 of this folder (jobs 101 102) is still queued or running"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(fs::path(out) / "slurm" / "submit-2"));
  fs::remove(fake + "/queue");

  // A controller that does not answer cannot say whether they still run: refused too.
  std::ofstream(fake + "/controller_down") << "";
  EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " --slurm", &log), 2) << log;
  EXPECT_NE(log.find("squeue did not answer"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(fs::path(out) / "slurm" / "submit-2"));
  fs::remove(fake + "/controller_down");

  // sbatch refuses: its message is shown and no submission folder is left behind.
  std::ofstream(fake + "/sbatch_fails_from") << "1";
  EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " --slurm", &log), 1) << log;
  EXPECT_NE(log.find("Invalid partition name specified"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(fs::path(out) / "slurm" / "submit-2"));

  // The array is queued but its merge is refused: the array is cancelled again, and said so.
  fs::remove(fake + "/calls");
  fs::remove(fake + "/log");
  std::ofstream(fake + "/sbatch_fails_from") << "2";
  EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " --slurm", &log), 1) << log;
  EXPECT_NE(log.find("cancelled array job 103 again, so nothing is left queued"), std::string::npos)
      << log;
  EXPECT_NE(Read(fake + "/log").find("scancel 103\n"), std::string::npos) << Read(fake + "/log");
}

TEST(SlurmTest, WithoutSbatchOrWithBadOptionsItExitsTwoAndWritesNothing) {
  const std::string scratch = ScratchDir("slurm_bad");
  const std::string out = scratch + "/out";
  std::string log;
  // No Slurm on PATH.
  fs::create_directories(scratch + "/empty_path");
  EXPECT_EQ(Shell("PATH=" + scratch + "/empty_path " + SILBENCH_CLI + " sweep " + kTiny +
                      " --out " + out + " --slurm",
                  &log),
            2)
      << log;
  EXPECT_NE(log.find("sbatch is not on PATH"), std::string::npos) << log;
  EXPECT_NE(log.find("--dry-run"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));

  const std::string fake = scratch + "/fake";
  fs::create_directories(fake);
  const std::map<std::string, std::string> bad = {
      {"--slurm --slurm-opt array=0-3", "'array' is set by silbench (use --array-size)"},
      {"--slurm --slurm-opt output=x.out", "'output' is set by silbench"},
      {"--slurm --slurm-opt p=debug", "long option name"},
      {"--slurm --slurm-opt 'Partition=x'", "long option name"},
      {"--slurm --array-size 5000", "--array-size"},
      {"--slurm --shard 0/2", "excludes"},
      {"--slurm --merge", "excludes"},
      {"--slurm-opt partition=x", "requires --slurm"},
      {"--cells 0,99", "cell 99 is not in the experiment (cells 0..8)"},
      {"--cells 0,x", "expected comma-separated cell indices"},
      {"--cells ''", "no cell given"},
      {"--slurm --slurm-opt arr=0-3", "'arr' (--array) is set by silbench"},
      {"--slurm --slurm-opt dep=afterok:1", "(--dependency) is set by silbench"},
      {"--slurm --slurm-opt clusters=other", "'clusters' is set by silbench"},
      {"--slurm --slurm-opt 'comment=my sweep'", "cannot carry"},
      {"--slurm --slurm-opt partition=a#b", "cannot carry"},
      {"--slurm --slurm-opt cpus-per-task=abc", "cpus-per-task: must be a whole number"},
      {"--slurm --slurm-opt cpus-per-task=300", "cpus-per-task: must be a whole number"},
      {"--slurm --cells 0", "excludes"},
      {"--slurm --no-report", "excludes"},
      {"--slurm --jobs 2", "excludes"},
      {"--slurm --dry-run --wait", "cannot go with --dry-run"},
  };
  for (const auto& [args, message] : bad) {
    EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out " + out + " " + args, &log), 2) << args << log;
    EXPECT_NE(log.find(message), std::string::npos) << args << ": " << log;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  EXPECT_FALSE(fs::exists(fake + "/log")) << "something was submitted";
  // An output path that #SBATCH --output cannot carry.
  EXPECT_EQ(FakeSlurmSweep(fake, kTiny + " --out '" + scratch + "/a b' --slurm", &log), 2) << log;
  EXPECT_NE(log.find("holds a blank"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(scratch + "/a b"));
  // A repeatable option takes one value each time: EXPERIMENT after it is still EXPERIMENT.
  EXPECT_EQ(
      FakeSlurmSweep(
          fake, "--slurm --slurm-opt partition=x " + kTiny + " --out " + out + " --dry-run", &log),
      0)
      << log;
}

const std::string kTinyCalibrate = SourceDir() + "/tests/data/sweeps/tiny_calibrate.yaml";

std::string CalibrationReference(const std::string& dir) {
  const std::string path = dir + "/reference.csv";
  std::ofstream(path) << "d_cm,v_mps,triggered,total,ptrig_pct,err_cm,t_ms\n"
                         "7,0.3,4,4,100,0.5,17\n7,0.9,4,4,100,0.6,7\n"
                         "10,0.3,4,4,100,0.8,27\n10,0.9,4,4,100,0.9,10\n";
  return path;
}

// calibrate --slurm: the cells are recorded by the array tasks, the fit job fits on the
// recordings and gives a local calibration's bytes; a missing recording stops the fit, named.
TEST(SlurmTest, CalibrationRecordsOnTheArrayAndFitsAfterIt) {
  const std::string scratch = ScratchDir("slurm_calibrate");
  const std::string fake = scratch + "/fake";
  fs::create_directories(fake);
  const std::string args = "calibrate " + kTinyCalibrate + " --reference " +
                           CalibrationReference(scratch) +
                           " --fit perception.detector.error_model.bias_x --max-evals 20 "
                           "--bootstrap 1 --out ";
  std::string log;
  ASSERT_EQ(Shell(std::string(SILBENCH_CLI) + " " + args + scratch + "/local", &log), 0) << log;

  const std::string out = scratch + "/cluster";
  ASSERT_EQ(Shell("FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm + ":/usr/bin:/bin " + SILBENCH_CLI +
                      " " + args + out + " --slurm --dry-run --array-size 2",
                  &log),
            0)
      << log;
  const fs::path sub = fs::path(out) / "slurm" / "submit-1";
  EXPECT_EQ(Read((sub / "cells.txt").string()), "0,2\n1,3\n");
  EXPECT_NE(Read((sub / "array.sbatch").string()).find("--record-only --cells \"$cells\""),
            std::string::npos);
  ASSERT_EQ(RunTask(fake, sub, 0, &log), 0) << log;
  const std::string fit = "FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm + ":/usr/bin:/bin bash " +
                          (sub / "fit.sbatch").string() + " 77";
  EXPECT_EQ(Shell(fit, &log), 1) << log;
  for (const char* cell : {"cell 1 (", "cell 3 ("}) {
    EXPECT_NE(log.find(std::string(cell)), std::string::npos) << log;
  }
  EXPECT_NE(log.find("has no recording: array task 1 (job 77_1): CANCELLED"), std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(out + "/calibrated.yaml"));
  ASSERT_EQ(RunTask(fake, sub, 1, &log), 0) << log;
  ASSERT_EQ(Shell(fit, &log), 0) << log;
  for (const char* f : {"fit.json", "calibrated.yaml", "cells.csv", "loo.csv", "report.html"}) {
    EXPECT_TRUE(Read(scratch + "/local/" + f) == Read(out + "/" + f)) << f << " differs";
  }

  // Keys before the detector: every evaluation runs the cells, so the fit job goes alone.
  fs::remove(fake + "/log");
  ASSERT_EQ(Shell("FAKE_SLURM=" + fake + " PATH=" + kFakeSlurm + ":/usr/bin:/bin " + SILBENCH_CLI +
                      " calibrate " + kTinyCalibrate + " --reference " + scratch +
                      "/reference.csv --fit perception.device.jitter_ms=0:8 --quick --out " +
                      scratch + "/simulate --slurm --slurm-opt cpus-per-task=4",
                  &log),
            0)
      << log;
  const fs::path alone = fs::path(scratch) / "simulate" / "slurm" / "submit-1";
  EXPECT_EQ(Read(fake + "/log"), "sbatch --parsable " + (alone / "fit.sbatch").string() + "\n");
  EXPECT_FALSE(fs::exists(alone / "array.sbatch"));
  EXPECT_NE(Read((alone / "fit.sbatch").string()).find("#SBATCH --cpus-per-task=4\n"),
            std::string::npos);
  EXPECT_NE(log.find("submitted fit job 101"), std::string::npos) << log;
}

TEST(SlurmTest, HelpExplainsTheClusterOptions) {
  std::string out;
  ASSERT_EQ(Shell(std::string(SILBENCH_CLI) + " sweep --help", &out), 0);
  for (const char* opt : {"--slurm", "--slurm-opt", "--slurm-setup", "--array-size", "--dry-run",
                          "--wait", "--cells", "--merge", "afterany"}) {
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
  }
  ASSERT_EQ(Shell(std::string(SILBENCH_CLI) + " calibrate --help", &out), 0);
  for (const char* opt : {"--slurm", "--slurm-opt", "--record-only", "--cells", "fit job"}) {
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
  }
}

}  // namespace
}  // namespace silbench
