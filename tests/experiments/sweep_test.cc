// `silbench sweep` as a user runs it: 1 and 2 workers give the same bytes; a sweep killed with
// SIGKILL and run again gives the same bytes as an uninterrupted one; array-job shards merge by
// key; bad experiments and foreign output folders exit 2 and write nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "test_util.h"

namespace silbench {
namespace {

namespace fs = std::filesystem;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

const std::string kTiny = SourceDir() + "/tests/data/sweeps/tiny.yaml";

int Sweep(const std::string& args, std::string* output = nullptr) {
  return silbench::testing::RunCapturing(std::string(SILBENCH_CLI) + " sweep " + args,
                                         "sweep_last_" + std::to_string(::getpid()) + ".log",
                                         output);
}

// Every file under `dir` (relative path -> bytes).
std::map<std::string, std::string> Tree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    files[fs::relative(e.path(), dir).generic_string()] = ss.str();
  }
  return files;
}

void ExpectSameTree(const std::string& a, const std::string& b) {
  const auto ta = Tree(a), tb = Tree(b);
  std::vector<std::string> names_a, names_b;
  for (const auto& [k, v] : ta) names_a.push_back(k);
  for (const auto& [k, v] : tb) names_b.push_back(k);
  ASSERT_EQ(names_a, names_b);
  for (const auto& [k, v] : ta) EXPECT_TRUE(v == tb.at(k)) << k << " differs";
}

// One uninterrupted sweep, run once and shared by the tests below.
const std::string& Reference() {
  static const std::string dir = [] {
    const std::string d = ScratchDir("sweep_reference_" + std::to_string(::getpid())) + "/out";
    std::string log;
    EXPECT_EQ(Sweep(kTiny + " --out " + d + " --jobs 2", &log), 0) << log;
    return d;
  }();
  return dir;
}

TEST(SweepTest, WritesEveryPromisedOutput) {
  const std::string& d = Reference();
  for (const char* f : {"results.csv", "regression.json", "report.html", "MANIFEST.sha256",
                        "sweep.json", "experiment.yaml", "plots/ptrig_vs_v.png",
                        "plots/err_vs_v.png", "plots/t_vs_v.png", "plots/trace.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(d) / f)) << f;
  }
  const auto tree = Tree(d);
  const std::string& csv = tree.at("results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "cell,targets.tube.diameter,belt.speed,repeat,d_m,v_mps,triggered,total,ptrig,"
            "err_mean_m,err_std_m,t_mean_s,t_std_s,centre_offset_mean_m,centre_offset_std_m,"
            "measured,calibration_latency_s,false_triggers,id_switches,frames,frames_dropped,seed,"
            "mota,motp,idf1,mot_idsw,hota,deta,assa,loca");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 10);
  const std::string& html = tree.at("report.html");
  for (const char* s : {"Bullet", "llvmpipe", "OpenCV", "git commit", "paper", "ratio",
                        "plots/t_vs_v.png", "grid:"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // The manifest names every other file with its SHA-256 (sha256sum -c reads it).
  const std::string& manifest = tree.at("MANIFEST.sha256");
  EXPECT_EQ(static_cast<std::size_t>(std::count(manifest.begin(), manifest.end(), '\n')),
            tree.size() - 1);
  const std::string check = "cd " + d + " && sha256sum --quiet -c MANIFEST.sha256";
  EXPECT_EQ(std::system(check.c_str()), 0);
}

// Variants: one column `variant` first, and the error budget's rows are the variants' means with
// their change against the first, as results.csv has them.
TEST(SweepTest, VariantsGiveAnErrorBudget) {
  const std::string d = ScratchDir("sweep_budget") + "/out";
  std::string log;
  ASSERT_EQ(Sweep(SourceDir() + "/tests/data/sweeps/tiny_budget.yaml --out " + d, &log), 0) << log;
  const auto tree = Tree(d);
  std::istringstream csv(tree.at("results.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.substr(0, 24), "cell,variant,belt.speed,");
  std::map<std::string, double> err_sum;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    err_sum[f[1]] += std::stod(f[9]);  // err_mean_m
  }
  ASSERT_EQ(err_sum.size(), 2u);
  std::istringstream budget(tree.at("error_budget.csv"));
  std::getline(budget, line);
  EXPECT_EQ(line.substr(0, 60), "variant,overrides,cells,ptrig_mean,err_mean_m,t_mean_s,d_ptr");
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(budget, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    rows[f[0]] = f;
  }
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows["no_blur"][1], "camera.motion_blur=false");
  EXPECT_NEAR(std::stod(rows["all"][4]), err_sum["all"] / 2, 1e-7);
  EXPECT_NEAR(std::stod(rows["no_blur"][4]), err_sum["no_blur"] / 2, 1e-7);
  EXPECT_NEAR(std::stod(rows["no_blur"][7]), (err_sum["no_blur"] - err_sum["all"]) / 2, 2e-7);
  EXPECT_EQ(std::stod(rows["all"][7]), 0.0);
  const std::string& html = tree.at("report.html");
  EXPECT_NE(html.find("Error budget"), std::string::npos);
  // With a reference: each cell's reference beside each variant, and how many are within.
  EXPECT_NE(html.find("Per cell: the reference and each variant"), std::string::npos);
  EXPECT_NE(html.find("<th>Ptrig all</th><th>Ptrig no_blur</th>"), std::string::npos);
  EXPECT_NE(html.find("cells within"), std::string::npos);
}

TEST(SweepTest, OneAndTwoWorkersGiveIdenticalBytes) {
  const std::string d = ScratchDir("sweep_one_worker") + "/out";
  std::string log;
  ASSERT_EQ(Sweep(kTiny + " --out " + d + " --jobs 1", &log), 0) << log;
  ExpectSameTree(Reference(), d);
  // Quiet when stderr is not a terminal: no progress line.
  EXPECT_EQ(log.find('\r'), std::string::npos);
}

TEST(SweepTest, KilledSweepResumesToIdenticalBytes) {
  const std::string d = ScratchDir("sweep_killed") + "/out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(SILBENCH_CLI, SILBENCH_CLI, "sweep", kTiny.c_str(), "--out", d.c_str(), "--jobs", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it (SIGKILL, no chance to clean up) once two cells have finished.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto finished = [&] {
    int n = 0;
    std::error_code ec;
    if (!fs::exists(d + "/cells", ec)) return 0;
    for (const auto& e : fs::directory_iterator(d + "/cells", ec))
      n += e.path().filename().string()[0] != '.' && fs::exists(e.path() / "cell.json", ec);
    return n;
  };
  while (finished() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it could be killed";
  const int done = finished();
  EXPECT_GE(done, 2);
  EXPECT_LT(done, 9);
  EXPECT_FALSE(fs::exists(d + "/results.csv"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the worker dies with it

  std::string log;
  ASSERT_EQ(Sweep(kTiny + " --out " + d + " --jobs 2", &log), 0) << log;
  EXPECT_NE(log.find(std::to_string(done) + " already done"), std::string::npos) << log;
  ExpectSameTree(Reference(), d);  // also: no temporary folder of the killed cell is left
  // Run again: nothing left to do, same bytes.
  ASSERT_EQ(Sweep(kTiny + " --out " + d, &log), 0) << log;
  EXPECT_NE(log.find("9 already done, 0 to run"), std::string::npos) << log;
  ExpectSameTree(Reference(), d);
}

TEST(SweepTest, ShardsOfAnArrayJobMergeByKey) {
  const std::string d = ScratchDir("sweep_shards") + "/out";
  std::string log;
  ASSERT_EQ(Sweep(kTiny + " --out " + d + " --shard 1/2 --jobs 1", &log), 0) << log;
  EXPECT_NE(log.find("shard done"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d + "/report.html"));
  ASSERT_EQ(Sweep(kTiny + " --out " + d + " --shard 0/2 --jobs 1", &log), 0) << log;
  ExpectSameTree(Reference(), d);
}

TEST(SweepTest, BadInputExitsTwoAndWritesNothing) {
  const std::string scratch = ScratchDir("sweep_bad");
  const std::string bad = SourceDir() + "/tests/data/bad_experiments/";
  for (const char* f :
       {"unknown_key.yaml", "empty_grid.yaml", "nonfinite_grid.yaml", "unknown_scene_key.yaml"}) {
    std::string log;
    EXPECT_EQ(Sweep(bad + f + " --out " + scratch + "/out", &log), 2) << f << ": " << log;
    EXPECT_NE(log.find(std::string("error: ") + bad + f), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(scratch + "/out")) << f;
  }
  std::string log;
  EXPECT_EQ(Sweep(kTiny + " --out " + scratch + "/out --jobs 300", &log), 2) << log;
  EXPECT_NE(log.find("--jobs"), std::string::npos) << log;
  EXPECT_EQ(Sweep(kTiny + " --out " + scratch + "/out --shard 2/2", &log), 2) << log;
  EXPECT_EQ(Sweep(kTiny + " --out " + scratch + "/out --shard two", &log), 2) << log;
  EXPECT_EQ(Sweep(SourceDir() + "/no/such.yaml --out " + scratch + "/out", &log), 2) << log;
  EXPECT_FALSE(fs::exists(scratch + "/out"));

  // A folder holding something else, or a sweep of another size, is refused untouched.
  fs::create_directories(scratch + "/other");
  std::ofstream(scratch + "/other/notes.txt") << "mine";
  EXPECT_EQ(Sweep(kTiny + " --out " + scratch + "/other", &log), 2) << log;
  EXPECT_EQ(Tree(scratch + "/other").size(), 1u);
  const auto before = Tree(Reference());
  EXPECT_EQ(Sweep(kTiny + " --out " + Reference() + " --quick", &log), 2) << log;
  EXPECT_NE(log.find("another experiment"), std::string::npos) << log;
  EXPECT_TRUE(Tree(Reference()) == before);
}

TEST(SweepTest, HelpExplainsEveryOption) {
  std::string out;
  EXPECT_EQ(Sweep("--help", &out), 0);
  for (const char* opt : {"EXPERIMENT", "--out", "--jobs", "--quick", "--shard", "report.html"}) {
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
  }
}

}  // namespace
}  // namespace silbench
