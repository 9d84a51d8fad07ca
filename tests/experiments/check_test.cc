// silbench check: expectations that hold pass; a violated bound fails naming metric and cell; a
// malformed file exits 2 naming key and line; baselines; sweeps per cell and overall.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using silbench::testing::RunCapturing;
using silbench::testing::ScratchDir;
using silbench::testing::SourceDir;

int Check(const std::string& args, std::string* out) {
  return RunCapturing(std::string(SILBENCH_CLI) + " check " + args, "check_last.log", out);
}

const std::string kScene = SourceDir() + "/scenes/tube_bench.yaml";

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kHeader =
    "targets: 2\n"
    "set: [perception.calibration.passes=0]\n"
    "baseline: base.json\n"
    "checks:\n";

TEST(CheckTest, HoldingExpectationsPassAndAViolatedBoundFails) {
  const std::string base = ScratchDir("check_tube");
  Write(base + "/ok.yaml", std::string(kHeader) +
                               "  - {metric: ptrig, min: 1.0}\n"
                               "  - {metric: err_mean_m, max: 0.02}\n"
                               "  - {metric: false_triggers, max: 0}\n");
  std::string log;
  ASSERT_EQ(Check(kScene + " --expect " + base + "/ok.yaml --out " + base + "/a --junit " + base +
                      "/a.xml",
                  &log),
            0)
      << log;
  EXPECT_NE(log.find("check passed: 3/3"), std::string::npos) << log;
  const json report = json::parse(io::ReadFile(base + "/a/check.json"));
  EXPECT_TRUE(report["passed"].get<bool>());
  EXPECT_EQ(report["checks"].size(), 3u);
  const std::string xml = io::ReadFile(base + "/a.xml");
  EXPECT_NE(xml.find("tests=\"3\" failures=\"0\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<testcase classname=\"run\" name=\"ptrig &gt;= 1\">"), std::string::npos)
      << xml;

  // One bound moved below what the run gives: exit 1, the table names metric and cell.
  Write(base + "/bad.yaml", std::string(kHeader) +
                                "  - {metric: ptrig, min: 1.0}\n"
                                "  - {metric: err_mean_m, max: 0.0001}\n");
  ASSERT_EQ(Check(kScene + " --expect " + base + "/bad.yaml --out " + base + "/b --junit " + base +
                      "/b.xml",
                  &log),
            1)
      << log;
  bool fail_row = false;  // the table's row: metric, cell, ..., FAIL
  std::istringstream rows(log);
  for (std::string row; std::getline(rows, row);) {
    fail_row |= row.rfind("err_mean_m ", 0) == 0 && row.find(" run ") != std::string::npos &&
                row.find("FAIL") != std::string::npos;
  }
  EXPECT_TRUE(fail_row) << log;
  EXPECT_NE(log.find("check FAILED: 1/2"), std::string::npos) << log;
  const json bad = json::parse(io::ReadFile(base + "/b/check.json"));
  EXPECT_FALSE(bad["passed"].get<bool>());
  EXPECT_EQ(bad["checks"][1]["cell"], "run");
  EXPECT_FALSE(bad["checks"][1]["passed"].get<bool>());
  EXPECT_NE(io::ReadFile(base + "/b.xml").find("<failure message=\"err_mean_m = "),
            std::string::npos);
}

TEST(CheckTest, BaselinesAreWrittenExplicitlyAndCompared) {
  const std::string base = ScratchDir("check_baseline");
  Write(base + "/e.yaml", std::string(kHeader) +
                              "  - {metric: t_mean_s, baseline: true, relative: 0.0}\n"
                              "  - {metric: ptrig, baseline: true}\n");
  std::string log;
  // No baseline yet: bad input, nothing run.
  EXPECT_EQ(Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/a", &log), 2);
  EXPECT_NE(log.find("--update-baseline"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(base + "/a"));
  ASSERT_EQ(
      Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/b --update-baseline", &log),
      0)
      << log;
  ASSERT_TRUE(fs::exists(base + "/base.json"));
  // Same seed, same results: the baseline holds exactly.
  ASSERT_EQ(Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/c", &log), 0) << log;
  // A baseline that says otherwise fails.
  json b = json::parse(io::ReadFile(base + "/base.json"));
  b["cells"]["run"]["t_mean_s"] = b["cells"]["run"]["t_mean_s"].get<double>() * 1.5;
  Write(base + "/base.json", b.dump());
  EXPECT_EQ(Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/d", &log), 1) << log;
  EXPECT_FALSE(
      json::parse(io::ReadFile(base + "/d/check.json"))["checks"][0]["passed"].get<bool>());
  EXPECT_TRUE(json::parse(io::ReadFile(base + "/d/check.json"))["checks"][1]["passed"].get<bool>());
}

TEST(CheckTest, MalformedExpectationsExitTwoNamingKeyAndLine) {
  const std::string base = ScratchDir("check_bad");
  std::string log;
  Write(base + "/a.yaml", "targets: 2\nchecks:\n  - {metric: ptrig, minimum: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/a.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("a.yaml:3"), std::string::npos) << log;
  EXPECT_NE(log.find("checks[0].minimum"), std::string::npos) << log;
  Write(base + "/b.yaml", "checks:\n  - {metric: pfire, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/b.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("unknown metric 'pfire'"), std::string::npos) << log;
  Write(base + "/c.yaml", "targets: many\nchecks:\n  - {metric: ptrig, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/c.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("c.yaml:1"), std::string::npos) << log;
  Write(base + "/e.yaml", "checks:\n  - {metric: ptrig, cell: belt, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("checks[0].cell"), std::string::npos) << log;  // before anything ran
  Write(base + "/f.yaml", "quick: true\nchecks:\n  - {metric: ptrig, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/f.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("f.yaml:1: key 'quick'"), std::string::npos) << log;
  Write(base + "/d.yaml", "checks:\n  - {metric: ptrig}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/d.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("min, max or baseline"), std::string::npos) << log;
  // A bad value in set: is named at its line of the expectations file (not as a --set), and
  // the scene is loaded before the output folder is made.
  Write(base + "/g.yaml",
        "targets: 2\nset:\n  - belt.speed=abc\nchecks:\n  - {metric: ptrig, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/g.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("g.yaml:3: key 'belt.speed'"), std::string::npos) << log;
  // A key given twice, and a complex key.
  Write(base + "/h.yaml", "targets: 2\ntargets: 3\nchecks:\n  - {metric: ptrig, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/h.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("given at line 1 and again at line 2"), std::string::npos) << log;
  Write(base + "/i.yaml", "? [a, b]\n: 1\nchecks:\n  - {metric: ptrig, min: 1}\n");
  EXPECT_EQ(Check(kScene + " --expect " + base + "/i.yaml --out " + base + "/o", &log), 2);
  EXPECT_NE(log.find("i.yaml:1: a key must be a name"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(base + "/o"));
}

// A mean over no samples is not 0: a max bound on it fails (here nothing is detected at all).
TEST(CheckTest, MetricsWithoutSamplesFail) {
  const std::string base = ScratchDir("check_nan");
  Write(base + "/e.yaml",
        "targets: 1\n"
        "set: [perception.calibration.passes=0, perception.detector.sat_min=250, "
        "perception.detector.sat_max=255]\n"
        "checks:\n"
        "  - {metric: err_mean_m, max: 0.02}\n"
        "  - {metric: triggered, max: 0}\n");
  std::string log;
  ASSERT_EQ(Check(kScene + " --expect " + base + "/e.yaml --out " + base + "/o", &log), 1) << log;
  const json r = json::parse(io::ReadFile(base + "/o/check.json"));
  EXPECT_FALSE(r["checks"][0]["passed"].get<bool>());
  EXPECT_TRUE(r["checks"][1]["passed"].get<bool>());
}

// A sweep: bounds per cell ("each", a named cell) and over all cells.
TEST(CheckTest, SweepCellsAndOverall) {
  const std::string base = ScratchDir("check_sweep");
  Write(base + "/exp.yaml", "name: mini\nscene: " + kScene +
                                "\nseed: 3\ntargets: 1\nquick_targets: 1\n"
                                "set:\n  perception.calibration.passes: 0\n"
                                "grid:\n  belt.speed: [0.4, 0.6]\n");
  Write(base + "/e.yaml",
        "checks:\n"
        "  - {metric: ptrig, min: 1}\n"
        "  - {metric: ptrig, cell: overall, min: 1}\n"
        "  - {metric: total, cell: overall, min: 2, max: 2}\n"
        "  - {metric: err_mean_m, cell: \"belt.speed=0.6 repeat=0\", max: 0.00001}\n");
  std::string log;
  ASSERT_EQ(
      Check(base + "/exp.yaml --expect " + base + "/e.yaml --out " + base + "/o --jobs 2", &log), 1)
      << log;
  const json r = json::parse(io::ReadFile(base + "/o/check.json"));
  ASSERT_EQ(r["checks"].size(), 5u) << log;  // ptrig for both cells, 2 overall, 1 named
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r["checks"][i]["passed"].get<bool>()) << i;
  EXPECT_FALSE(r["checks"][4]["passed"].get<bool>());
  EXPECT_NE(r["checks"][4]["cell"].get<std::string>().find("0.6"), std::string::npos);
}

// The project's own gate on its default scenes (what CI runs).
TEST(CheckTest, ProjectGateOnTheDefaultScenes) {
  const std::string base = ScratchDir("check_gate");
  std::string log;
  EXPECT_EQ(Check(kScene + " --expect " + SourceDir() +
                      "/experiments/expectations/tube_bench.yaml --out " + base + "/tube",
                  &log),
            0)
      << log;
  EXPECT_EQ(Check(SourceDir() + "/scenes/litchi_bench.yaml --expect " + SourceDir() +
                      "/experiments/expectations/litchi_bench.yaml --out " + base + "/litchi",
                  &log),
            0)
      << log;
  EXPECT_EQ(Check(SourceDir() + "/scenes/litchi_orchard.yaml --expect " + SourceDir() +
                      "/experiments/expectations/litchi_orchard.yaml --out " + base + "/orchard",
                  &log),
            0)
      << log;
  EXPECT_NE(log.find("abs_err_m_mean               preposition"), std::string::npos) << log;
}

// An orchard scene's only cell is the pre-positioning's; the picking cells are not there.
TEST(CheckTest, OrchardScenesCheckThePrepositioningAndTheFruitTracking) {
  const std::string base = ScratchDir("check_orchard");
  const std::string expect = base + "/x.yaml";
  std::ofstream(expect) << "views: 1\nchecks:\n  - {metric: found_rate, cell: kmeans_harris, "
                           "min: 0.5}\n";
  std::string log;
  EXPECT_EQ(Check(SourceDir() + "/scenes/litchi_orchard.yaml --expect " + expect + " --out " +
                      base + "/out",
                  &log),
            2);
  EXPECT_NE(log.find("no cell 'kmeans_harris' in this target; cells: fruit_track, preposition"),
            std::string::npos)
      << log;
}

}  // namespace
}  // namespace silbench::experiments
