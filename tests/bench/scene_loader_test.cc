// Scene files: the shipped scene loads; every malformed file of the corpus in
// tests/data/bad_scenes is rejected with an InputError naming the file, the key and the line.
#include "silbench/bench/scene/scene_loader.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "silbench/core/errors.h"
#include "test_util.h"

namespace silbench::bench {
namespace {

using silbench::testing::SourceDir;

TEST(SceneLoaderTest, ShippedBenchSceneLoadsWithPaperDefaults) {
  const TubeBenchConfig c = silbench::testing::LoadBench();
  EXPECT_EQ(c.rig.world.targets.spacing, 1.5);
  EXPECT_EQ(c.rig.camera.width, 848);
  EXPECT_EQ(c.rig.camera.height, 480);
  EXPECT_EQ(c.rig.camera.fps, 30.0);
  ASSERT_EQ(c.rig.world.beam_sensor.beams.size(), 2u);
  EXPECT_NEAR(c.rig.world.beam_sensor.beams[1].z - c.rig.world.beam_sensor.beams[0].z, 0.020,
              1e-12);
  EXPECT_LT(c.rig.world.beam_sensor.response_delay_ms, 10.0);
  EXPECT_GE(c.rig.world.physics.rate_hz, 240.0);
}

TEST(SceneLoaderTest, SetOverridesAnyKey) {
  const TubeBenchConfig c = silbench::testing::LoadBench(
      {"belt.speed=0.7", "targets.tube.diameter=0.04", "camera.position=[0, -1.2, 1.0]",
       "beam_sensor.beams=[{z: 0.05}]"});
  EXPECT_EQ(c.rig.world.belt.speed, 0.7);
  EXPECT_EQ(c.rig.world.targets.tube.diameter, 0.04);
  EXPECT_EQ(c.rig.camera.position.y(), -1.2);
  ASSERT_EQ(c.rig.world.beam_sensor.beams.size(), 1u);
  EXPECT_EQ(c.rig.world.beam_sensor.beams[0].z, 0.05);
}

TEST(SceneLoaderTest, BadSetIsNamed) {
  try {
    silbench::testing::LoadBench({"belt.sped=0.7"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "belt.sped");
    EXPECT_NE(std::string(e.what()).find("--set belt.sped=0.7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(silbench::testing::LoadBench({"belt.speed=2"}), InputError);
  EXPECT_THROW(silbench::testing::LoadBench({"nokey"}), InputError);
  EXPECT_THROW(silbench::testing::LoadBench({"belt.speed.x=1"}), InputError);
}

// camera.motion_blur: a method (integrate, fast) or a flag (true: the default method, false:
// off); anything else names the key and the choices.
TEST(SceneLoaderTest, MotionBlurTakesAMethodOrAFlag) {
  using M = silbench::sim::CameraConfig::BlurMethod;
  const auto method = [](const char* v) {
    return silbench::testing::LoadBench({std::string("camera.motion_blur=") + v}).rig.camera;
  };
  EXPECT_TRUE(method("fast").motion_blur);
  EXPECT_EQ(method("fast").blur_method, M::kFast);
  EXPECT_TRUE(method("integrate").motion_blur);
  EXPECT_EQ(method("integrate").blur_method, M::kIntegrate);
  EXPECT_TRUE(method("true").motion_blur);
  EXPECT_EQ(method("true").blur_method, M::kFast);  // the default method
  EXPECT_FALSE(method("false").motion_blur);
  try {
    method("sideways");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "camera.motion_blur");
    EXPECT_NE(std::string(e.what()).find("integrate, fast, true, false"), std::string::npos)
        << e.what();
  }
}

TEST(SceneLoaderTest, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadScene("/nonexistent/scene.yaml"), InputError);
}

struct BadScene {
  const char* file;
  const char* key;   // dotted key the error must name ("" for file-level errors)
  int line;          // 1-based, 0 = not checked
  const char* says;  // a phrase the message must contain
};

void PrintTo(const BadScene& b, std::ostream* os) { *os << b.file; }

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRejectedWithFileKeyAndLine) {
  const BadScene& b = GetParam();
  const std::string path = SourceDir() + "/tests/data/bad_scenes/" + b.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  SceneLoadOptions o;
  o.assets_dir = SourceDir() + "/assets";
  try {
    LoadScene(path, o);
    FAIL() << b.file << " was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), path) << what;
    EXPECT_EQ(e.key(), b.key) << what;
    if (b.line > 0) {
      EXPECT_EQ(e.line(), b.line) << what;
    }
    EXPECT_NE(what.find(b.says), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadSceneTest,
    ::testing::Values(
        BadScene{"unknown_key.yaml", "belt.sped", 4, "unknown key"},
        BadScene{"wrong_type.yaml", "belt.speed", 2, "expected a number"},
        BadScene{"speed_out_of_range.yaml", "belt.speed", 3, "[0, 1]"},
        BadScene{"speed_nan.yaml", "belt.speed", 2, "finite"},
        BadScene{"exposure_inf.yaml", "camera.exposure_ms", 2, "finite"},
        BadScene{"missing_asset.yaml", "targets.asset", 2, "asset not found"},
        BadScene{"asset_traversal.yaml", "belt.asset", 2, "'..'"},
        BadScene{"bad_yaml.yaml", "", 0, "invalid YAML"}, BadScene{"not_a_map.yaml", "", 1, "map"},
        BadScene{"empty.yaml", "", 0, "empty"},
        BadScene{"negative_mass.yaml", "targets.tube.mass", 3, "[0.001, 50]"},
        BadScene{"zero_diameter.yaml", "targets.tube.diameter", 3, "[0.005, 0.5]"},
        BadScene{"delay_too_long.yaml", "beam_sensor.response_delay_ms", 2, "< 10 ms"},
        BadScene{"short_vector.yaml", "camera.position", 2, "3 numbers"},
        BadScene{"list_item_unknown_key.yaml", "targets.list[1].colour", 4, "unknown key"},
        BadScene{"tube_off_belt.yaml", "targets.tube.y", 3, "does not fit"},
        BadScene{"rate_too_low.yaml", "physics.rate_hz", 2, "[240, 10000]"},
        BadScene{"width_not_integer.yaml", "camera.width", 2, "integer"},
        BadScene{"section_not_map.yaml", "belt", 1, "map"},
        BadScene{"spacing_below_diameter.yaml", "targets.spacing", 3, "diameter"},
        BadScene{"duplicate_section.yaml", "belt", 5, "given at line 1 and again at line 5"},
        BadScene{"duplicate_key.yaml", "belt.speed", 4, "given at line 2 and again at line 4"},
        BadScene{"complex_key.yaml", "", 3, "YAML complex key"},
        BadScene{"up_parallel.yaml", "camera.up", 4, "parallel to the viewing direction"},
        BadScene{"deep_flow.yaml", "", 2, "nested deeper than 64"},
        BadScene{"prop_zero_size.yaml", "scenery.props[0].size[1]", 3, "(0, 100]"},
        BadScene{"prop_shape_on_tube.yaml", "scenery.props[0].shape", 3, "unknown key"},
        BadScene{"negative_texture_variant.yaml", "belt.texture_variant", 2, "[0, 1844"},
        BadScene{"scoring_out_of_range.yaml", "scoring.min_visible_fraction", 2, "[0, 1]"},
        BadScene{
            "deep_blocks.yaml",
            "camera.k0.k1.k2.k3.k4.k5.k6.k7.k8.k9.k10.k11.k12.k13.k14.k15.k16.k17.k18.k19.k20.k21."
            "k22.k23.k24.k25.k26.k27.k28.k29.k30.k31.k32.k33.k34.k35.k36.k37.k38.k39.k40.k41.k42."
            "k43.k44.k45.k46.k47.k48.k49.k50.k51.k52.k53.k54.k55.k56.k57.k58.k59.k60.k61.k62.k63",
            0, "nested deeper than 64"}),
    [](const ::testing::TestParamInfo<BadScene>& info) {
      std::string n = info.param.file;
      return n.substr(0, n.find('.'));
    });

// The keys the dataset randomiser sets (issue 33, point 6) are scene keys: props, texture
// variants, and the closed loop's own distractor thresholds (never the dataset's).
TEST(SceneLoaderTest, PropsTextureVariantsAndScoringAreSceneKeys) {
  const TubeBenchConfig c = silbench::testing::LoadBench(
      {"scenery.props=[{position: [0.1, 0.6, 0.2], size: [0.2, 0.3, 0.4], yaw_deg: 30, color: "
       "[0.2, 0.3, 0.4]}]",
       "belt.texture_variant=18446744073709551615", "targets.texture_variant=7",
       "scoring.min_visible_pixels=40", "dataset.min_visible_pixels=3"});
  ASSERT_EQ(c.rig.scenery.props.size(), 1u);
  EXPECT_EQ(c.rig.scenery.props[0].size.z(), 0.4);
  EXPECT_EQ(c.rig.scenery.props[0].yaw_deg, 30.0);
  EXPECT_EQ(c.rig.scenery.props[0].color.y(), 0.3);
  EXPECT_EQ(c.rig.world.belt.texture_variant, 18446744073709551615ull);
  EXPECT_EQ(c.rig.world.targets.texture_variant, 7u);
  EXPECT_EQ(c.scoring.min_visible_pixels, 40);
  EXPECT_EQ(c.scoring.min_visible_fraction, 0.1);
  EXPECT_EQ(c.dataset.min_visible_pixels, 3);
  SceneLoadOptions o;
  o.overrides = {"props=[{shape: leaf, position: [0, 0.4, 1.2], size: [0.1, 0.05, 1]}]",
                 "fruit_texture_variant=5"};
  const LitchiBenchConfig l = LoadLitchiScene(SourceDir() + "/scenes/litchi_bench.yaml", o);
  ASSERT_EQ(l.rig.props.size(), 1u);
  EXPECT_EQ(l.rig.props[0].shape, sim::PropShape::kLeaf);
  EXPECT_EQ(l.rig.fruit_texture_variant, 5u);
  EXPECT_EQ(l.rig.look, sim::LitchiLook::kReal);
  // The plants' reference: the look and the tree as before (a set-file of two keys).
  SceneLoadOptions r;
  AddSetFile(SourceDir() + "/scenes/reference/litchi_reference_plants.yaml", &r);
  const LitchiBenchConfig ref = LoadLitchiScene(SourceDir() + "/scenes/litchi_orchard.yaml", r);
  EXPECT_EQ(ref.rig.look, sim::LitchiLook::kReference);
  EXPECT_EQ(ref.orchard.tree, sim::OrchardTree::kSticks);
  EXPECT_EQ(LoadLitchiScene(SourceDir() + "/scenes/litchi_orchard.yaml").orchard.tree,
            sim::OrchardTree::kGrown);
  SceneLoadOptions bad;
  bad.overrides = {"look=pretty"};
  try {
    LoadLitchiScene(SourceDir() + "/scenes/litchi_bench.yaml", bad);
    ADD_FAILURE() << "look=pretty was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("look"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reference"), std::string::npos) << e.what();
  }
}

// A litchi scene's learned stages that name no model run the shipped one, each with its classes
// (fruits for fruit-track and the picking segmenter, clusters for pre-positioning); a model the
// scene names keeps every class unless it says which.
TEST(SceneLoaderTest, LitchiStagesWithoutAModelRunTheShippedOne) {
  SceneLoadOptions o;
  o.overrides = {"fruit_track.detector.kind=onnx", "preposition.detector.kind=onnx",
                 "picking.segmenter.kind=onnx"};
  const LitchiBenchConfig l = LoadLitchiScene(SourceDir() + "/scenes/litchi_orchard.yaml", o);
  const std::string shipped = (std::filesystem::path(SourceDir()) / "assets" / kShippedLitchiModel)
                                  .lexically_normal()
                                  .string();
  EXPECT_EQ(l.fruit_track.detector.onnx.model, shipped);
  EXPECT_EQ(l.fruit_track.detector.onnx.classes, (std::vector<int>{0, 1}));
  EXPECT_EQ(l.fruit_track.detector.onnx.input_size, 640);
  EXPECT_EQ(l.preposition.detector.onnx.model, shipped);
  EXPECT_EQ(l.preposition.detector.onnx.classes, (std::vector<int>{kShippedLitchiClusterClass}));
  EXPECT_EQ(l.picking.segmenter.net.model, shipped);
  EXPECT_EQ(l.picking.segmenter.net.classes, (std::vector<int>{0, 1}));
  o.overrides.push_back("fruit_track.detector.model=" + shipped);
  const LitchiBenchConfig named = LoadLitchiScene(SourceDir() + "/scenes/litchi_orchard.yaml", o);
  EXPECT_TRUE(named.fruit_track.detector.onnx.classes.empty());
}

// dataset.frame_stride must divide camera.fps only where a dataset is made (issue 15: `run
// --set camera.fps=25` was refused for the dataset section's sake).
TEST(SceneLoaderTest, TheDatasetStrideIsCheckedOnlyForDatasets) {
  SceneLoadOptions o;
  o.overrides = {"camera.fps=25", "dataset.frame_stride=2"};
  EXPECT_NO_THROW(LoadScene(SourceDir() + "/scenes/tube_bench.yaml", o));
  o.for_dataset = true;
  try {
    LoadScene(SourceDir() + "/scenes/tube_bench.yaml", o);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "dataset.frame_stride") << e.what();
    EXPECT_NE(std::string(e.what()).find("must divide camera.fps"), std::string::npos) << e.what();
  }
}

// The corpus table above covers every file in the folder.
TEST(BadSceneCorpusTest, EveryFileIsListed) {
  int files = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(SourceDir() + "/tests/data/bad_scenes")) {
    files += e.path().extension() == ".yaml";
  }
  EXPECT_EQ(files, 30);
}

}  // namespace
}  // namespace silbench::bench
