// Experiment files: the table5 grid expands to its nine cells with stable keys and seeds; every
// malformed file of the corpus is rejected naming the file, key and line.
#include "silbench/experiments/sweep/experiment.h"

#include <gtest/gtest.h>

#include <set>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/io/output_dir.h"
#include "test_util.h"

namespace silbench {
namespace {

using experiments::Experiment;
using experiments::LoadExperiment;
using silbench::testing::SourceDir;

TEST(ExperimentTest, Table5IsThePapersGrid) {
  const Experiment e = LoadExperiment(SourceDir() + "/experiments/table5.yaml");
  ASSERT_EQ(e.cells.size(), 9u);
  EXPECT_EQ(e.targets, 50);
  EXPECT_EQ(e.grid_keys, (std::vector<std::string>{"targets.tube.diameter", "belt.speed"}));
  EXPECT_EQ(e.cells[0].key, "targets.tube.diameter=0.04 belt.speed=0.3 repeat=0");
  EXPECT_EQ(e.cells[8].key, "targets.tube.diameter=0.10 belt.speed=0.7 repeat=0");
  EXPECT_EQ(e.cells[5].slug, "targets.tube.diameter=0.07__belt.speed=0.7");
  std::set<std::uint64_t> seeds;
  for (const auto& c : e.cells) seeds.insert(c.seed);
  EXPECT_EQ(seeds.size(), 9u);
  ASSERT_EQ(e.reference.size(), 9u);
  EXPECT_DOUBLE_EQ(e.reference[8].err_cm, 2.37);

  const silbench::bench::TubeBenchConfig c = experiments::ConfigForCell(e, e.cells[5], false);
  EXPECT_DOUBLE_EQ(c.rig.world.targets.tube.diameter, 0.07);
  EXPECT_DOUBLE_EQ(c.rig.world.belt.speed, 0.7);
  EXPECT_DOUBLE_EQ(c.rig.world.targets.spacing, 1.5);
  EXPECT_EQ(c.rig.world.targets.count, 50);
  EXPECT_EQ(c.seed, e.cells[5].seed);
  EXPECT_EQ(experiments::ConfigForCell(e, e.cells[5], true).rig.world.targets.count,
            e.quick_targets);
}

TEST(ExperimentTest, CellSeedsDependOnlyOnTheKey) {
  // The seed of a cell is a fixed function of the experiment seed and the cell key, so
  // reordering workers (or the grid) never changes a cell's result.
  const Experiment e = LoadExperiment(SourceDir() + "/experiments/table5.yaml");
  EXPECT_EQ(e.cells[3].seed,
            StreamSeed(e.seed,
                       experiments::Fnv1a64("targets.tube.diameter=0.07 belt.speed=0.3 repeat=0")));
  EXPECT_EQ(experiments::Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(experiments::Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
}

// The detectors' Table 5: the detector is `paired`, so both detectors' cells of a grid point run
// on one seed, and the classical cells are table5.yaml's own.
TEST(ExperimentTest, Table5DetectorsPairsTheDetectorsOnTable5sSeeds) {
  const Experiment t5 = LoadExperiment(SourceDir() + "/experiments/table5.yaml");
  const Experiment e = LoadExperiment(SourceDir() + "/experiments/table5_detectors.yaml");
  ASSERT_EQ(e.cells.size(), 18u);
  EXPECT_EQ(e.paired, std::vector<std::string>{"perception.detector.kind"});
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(e.cells[i].params[0].value, "classical");
    EXPECT_EQ(e.cells[i + 9].params[0].value, "onnx");
    EXPECT_EQ(e.cells[i].seed, t5.cells[i].seed) << i;
    EXPECT_EQ(e.cells[i + 9].seed, t5.cells[i].seed) << i;
    EXPECT_NE(e.cells[i].slug, e.cells[i + 9].slug);
  }
  const silbench::bench::TubeBenchConfig c = experiments::ConfigForCell(e, e.cells[9], false);
  EXPECT_EQ(c.pipeline.detector.kind, perception::DetectorKind::kOnnx);
}

// The error budget's variants: crossed with the grid (variant first), paired on table5's seeds,
// each applying its overrides.
TEST(ExperimentTest, VariantsCrossTheGridPairedWithTheirOverrides) {
  const Experiment t5 = LoadExperiment(SourceDir() + "/experiments/table5.yaml");
  const Experiment e = LoadExperiment(SourceDir() + "/experiments/table5_error_budget.yaml");
  ASSERT_EQ(e.variants.size(), 6u);
  ASSERT_EQ(e.cells.size(), 54u);
  EXPECT_EQ(e.grid_keys.front(), experiments::kVariantKey);
  EXPECT_EQ(e.cells[0].key, "variant=all targets.tube.diameter=0.04 belt.speed=0.3 repeat=0");
  for (std::size_t v = 0; v < 6; ++v) {
    for (std::size_t i = 0; i < 9; ++i) {
      EXPECT_EQ(e.cells[9 * v + i].params[0].value, e.variants[v].name);
      EXPECT_EQ(e.cells[9 * v + i].seed, t5.cells[i].seed) << v << " " << i;
    }
  }
  const auto all = experiments::ConfigForCell(e, e.cells[4], false);
  const auto no_blur = experiments::ConfigForCell(e, e.cells[9 + 4], false);
  const auto no_shadows = experiments::ConfigForCell(e, e.cells[36 + 4], false);
  const auto ideal = experiments::ConfigForCell(e, e.cells[45 + 4], false);
  EXPECT_TRUE(all.rig.lighting.shadows);
  EXPECT_FALSE(no_shadows.rig.lighting.shadows);
  EXPECT_TRUE(all.rig.camera.motion_blur);
  EXPECT_FALSE(no_blur.rig.camera.motion_blur);
  EXPECT_TRUE(no_blur.rig.camera.imager.noise);
  EXPECT_FALSE(ideal.rig.camera.motion_blur || ideal.rig.camera.imager.noise ||
               ideal.rig.camera.lens_distortion || ideal.rig.lighting.shadows);
  EXPECT_DOUBLE_EQ(ideal.rig.world.belt.speed, 0.5);
}

// The main job's experiment: the committed calibration as a variant ({set_file: ...}) beside the
// physics-only bench, both on table5.yaml's seeds.
TEST(ExperimentTest, AVariantTakesASetFilesOverrides) {
  const Experiment e = LoadExperiment(SourceDir() + "/experiments/table5_calibrated.yaml");
  const Experiment t5 = LoadExperiment(SourceDir() + "/experiments/table5.yaml");
  ASSERT_EQ(e.variants.size(), 2u);
  ASSERT_EQ(e.cells.size(), 18u);
  const std::string cal =
      SourceDir() + "/experiments/calibration/trunk_seek_table5/calibrated.yaml";
  const std::vector<silbench::bench::SetFileEntry> entries = silbench::bench::ReadSetFile(cal);
  ASSERT_EQ(e.variants[0].overrides.size(), entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    EXPECT_EQ(e.variants[0].overrides[i].key, entries[i].key);
    EXPECT_EQ(e.variants[0].overrides[i].file, cal);
  }
  EXPECT_TRUE(e.variants[1].overrides.empty());
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(e.cells[i].seed, t5.cells[i].seed);
    EXPECT_EQ(e.cells[9 + i].seed, t5.cells[i].seed);
  }
  const auto calibrated = experiments::ConfigForCell(e, e.cells[4], false);
  const auto physics = experiments::ConfigForCell(e, e.cells[9 + 4], false);
  EXPECT_TRUE(calibrated.pipeline.detector.error_model.enabled);
  EXPECT_GT(calibrated.pipeline.detector.error_model.bias_x, 0.1);
  EXPECT_FALSE(physics.pipeline.detector.error_model.enabled);
}

TEST(ExperimentTest, Sha256MatchesTheStandardVectors) {
  EXPECT_EQ(io::Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(io::Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

struct BadExperiment {
  std::string file;
  std::string error_file;  // the file the error names ("" = the experiment itself)
  std::string key;
  int line;
  std::string message;
};

void PrintTo(const BadExperiment& b, std::ostream* os) { *os << b.file; }

class BadExperimentTest : public ::testing::TestWithParam<BadExperiment> {};

TEST_P(BadExperimentTest, IsRejectedNamingFileKeyAndLine) {
  const BadExperiment& b = GetParam();
  const std::string path = SourceDir() + "/tests/data/bad_experiments/" + b.file;
  try {
    (void)LoadExperiment(path);
    FAIL() << b.file << " was accepted";
  } catch (const InputError& e) {
    const std::string expected_file =
        b.error_file.empty() ? path : SourceDir() + "/tests/data/bad_experiments/" + b.error_file;
    EXPECT_EQ(e.file(), expected_file) << e.what();
    EXPECT_EQ(e.key(), b.key) << e.what();
    EXPECT_EQ(e.line(), b.line) << e.what();
    EXPECT_NE(e.message().find(b.message), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadExperimentTest,
    ::testing::Values(
        BadExperiment{"unknown_key.yaml", "", "grids", 3, "unknown key"},
        BadExperiment{"empty_grid.yaml", "", "grid", 3, "the grid is empty"},
        BadExperiment{"empty_axis.yaml", "", "grid.belt.speed", 4, "empty list"},
        BadExperiment{"axis_not_list.yaml", "", "grid.belt.speed", 4, "expected a list"},
        BadExperiment{"nonfinite_grid.yaml", "", "grid.belt.speed", 6, "finite"},
        BadExperiment{"nonfinite_set.yaml", "", "set.camera.exposure_ms", 4, "finite"},
        BadExperiment{"unknown_scene_key.yaml", "", "belt.sped", 5, "unknown key"},
        BadExperiment{"out_of_range.yaml", "", "belt.speed", 6, "must be in [0, 1], got -5"},
        BadExperiment{"duplicate_value.yaml", "", "grid.belt.speed", 4, "given twice"},
        BadExperiment{"grid_and_cells.yaml", "", "cells", 6, "not both"},
        BadExperiment{"missing_scene.yaml", "", "scene", 1, "no such scene file"},
        BadExperiment{"no_grid.yaml", "", "grid", 0, "missing"},
        BadExperiment{"zero_targets.yaml", "", "targets", 2, "must be in [1, 100000]"},
        BadExperiment{"seed_in_grid.yaml", "", "grid.seed", 4, "set by the experiment"},
        BadExperiment{"set_and_grid.yaml", "", "grid.belt.speed", 6, "also given under set"},
        BadExperiment{"cells_mismatch.yaml", "", "cells[1]", 5, "same keys"},
        BadExperiment{"not_yaml.yaml", "", "", 5, "not valid YAML"},
        BadExperiment{"duplicate_grid_key.yaml", "", "grid.belt.speed", 5,
                      "given at line 4 and again at line 5"},
        BadExperiment{"duplicate_top_key.yaml", "", "targets", 5,
                      "given at line 2 and again at line 5"},
        BadExperiment{"complex_key.yaml", "", "grid", 4, "YAML complex key"},
        BadExperiment{"litchi_scene.yaml", "", "scene", 1, "is a litchi picking scene"},
        BadExperiment{"huge_grid.yaml", "", "grid", 4, "more than 100000 cells (400 x 300"},
        BadExperiment{"paired_not_grid.yaml", "", "paired[1]", 4, "not a grid key"},
        BadExperiment{"bad_reference.yaml", "bad_reference.csv", "v_mps", 4, "finite number"},
        BadExperiment{"variant_overrides_grid.yaml", "", "variants.slow.belt.speed", 6,
                      "also given under set or grid"},
        BadExperiment{"variant_bad_value.yaml", "", "lighting.illuminance_lux", 7,
                      "must be in [0.1, 200000]"},
        BadExperiment{"variants_not_map.yaml", "", "variants", 4, "expected a map of names"},
        BadExperiment{"variant_missing_set_file.yaml", "", "variants.calibrated.set_file", 5,
                      "no such set file"}),
    [](const ::testing::TestParamInfo<BadExperiment>& info) {
      std::string name = info.param.file.substr(0, info.param.file.find('.'));
      return name;
    });

TEST(PlotTest, NiceTicksAndDeterministicCharts) {
  const std::vector<double> t = experiments::NiceTicks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_NEAR(t[1], 0.2, 1e-12);
  EXPECT_NEAR(experiments::NiceTicks(0.3, 0.7, 4)[1] - experiments::NiceTicks(0.3, 0.7, 4)[0], 0.1,
              1e-12);
  experiments::LineChart chart;
  chart.title = "t";
  chart.series.push_back({"a", {0.3, 0.5, 0.7}, {1, 2, 3}, experiments::SeriesColor(0), false});
  chart.series.push_back({"b", {0.3, 0.5, 0.7}, {3, 2, 1}, experiments::SeriesColor(1), true});
  const ImageRgb8 a = experiments::DrawLineChart(chart, 640, 400);
  const ImageRgb8 b = experiments::DrawLineChart(chart, 640, 400);
  EXPECT_EQ(a.width, 640);
  EXPECT_EQ(a.height, 400);
  EXPECT_TRUE(a.data == b.data);
  // The series are drawn: the first series' colour appears in the image.
  int coloured = 0;
  for (std::size_t i = 0; i + 2 < a.data.size(); i += 3) {
    coloured += a.data[i] == 31 && a.data[i + 1] == 119 && a.data[i + 2] == 180;
  }
  EXPECT_GT(coloured, 100);
}

}  // namespace
}  // namespace silbench
