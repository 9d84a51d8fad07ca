// glTF assets: the project's assets load as low-poly meshes; every malformed file of the corpus
// in tests/data/bad_gltf is rejected with an InputError naming it, never a crash.
#include <gtest/gtest.h>

#include <filesystem>

#include "silbench/core/errors.h"
#include "silbench/sim/render/gltf_asset.h"
#include "test_util.h"

namespace silbench::sim::render {
namespace {

using silbench::testing::SourceDir;

std::string Corpus(const std::string& name) { return SourceDir() + "/tests/data/bad_gltf/" + name; }

TEST(GltfLoaderTest, ProjectAssetsLoadAndStayLowPoly) {
  const Asset tube = LoadGltfAsset(SourceDir() + "/assets/tube.gltf");
  EXPECT_EQ(tube.TriangleCount(), 128u);
  const Asset belt = LoadGltfAsset(SourceDir() + "/assets/belt.gltf");
  EXPECT_EQ(belt.TriangleCount(), 12u);
  ASSERT_EQ(belt.textures.size(), 1u);
  EXPECT_EQ(belt.textures[0].width, 64);
  EXPECT_EQ(belt.primitives[0].texture, 0);
  // The unit tube spans [-0.5, 0.5] in every axis.
  float lo = 1e9f, hi = -1e9f;
  for (float v : tube.primitives[0].positions) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_FLOAT_EQ(lo, -0.5f);
  EXPECT_FLOAT_EQ(hi, 0.5f);
}

TEST(GltfLoaderTest, MinimalValidTriangleLoads) {
  const Asset a = LoadGltfAsset(Corpus("ok_triangle.gltf"));
  ASSERT_EQ(a.primitives.size(), 1u);
  EXPECT_EQ(a.TriangleCount(), 1u);
  EXPECT_EQ(a.primitives[0].normals.size(), 9u);  // flat normals computed
  EXPECT_FLOAT_EQ(a.primitives[0].normals[2], 1.0f);
}

struct BadGltf {
  const char* file;
  const char* says;
};

void PrintTo(const BadGltf& b, std::ostream* os) { *os << b.file; }

class BadGltfTest : public ::testing::TestWithParam<BadGltf> {};

TEST_P(BadGltfTest, IsRejectedNamingTheFile) {
  const std::string path = Corpus(GetParam().file);
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    LoadGltfAsset(path);
    FAIL() << path << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(GetParam().says), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadGltfTest,
    ::testing::Values(BadGltf{"absolute_uri.gltf", "absolute paths are not allowed"},
                      BadGltf{"dotdot_uri.gltf", "'..' is not allowed"},
                      BadGltf{"scheme_uri.gltf", "URI schemes are not allowed"},
                      BadGltf{"data_uri.gltf", "URI schemes are not allowed"},
                      BadGltf{"image_scheme.gltf", "URI schemes are not allowed"},
                      BadGltf{"huge_buffer.gltf", "exceeds the limit"},
                      BadGltf{"short_buffer.gltf", "byteLength says"},
                      BadGltf{"missing_bin.gltf", "file not found"},
                      BadGltf{"accessor_oob.gltf", "past the end of its bufferView"},
                      BadGltf{"index_count_oob.gltf", "past the end of its bufferView"},
                      BadGltf{"index_oob.gltf", ">= vertex count"},
                      BadGltf{"bad_component.gltf", "expected float"},
                      BadGltf{"node_cycle.gltf", "deeper than 32"},
                      BadGltf{"node_oob.gltf", "out of range"},
                      BadGltf{"no_triangles.gltf", "no triangles"},
                      BadGltf{"bufferview_oob.gltf", "past the end of its buffer"},
                      BadGltf{"invalid_json.gltf", "invalid JSON"},
                      BadGltf{"not_object.gltf", "JSON object"},
                      BadGltf{"image_view_offset.gltf", "past the end of its buffer"},
                      BadGltf{"image_view_offset_small.gltf", "past the end of its buffer"},
                      BadGltf{"image_view_index.gltf", "images[0].bufferView"},
                      BadGltf{"view_buffer_index.gltf", "bufferViews[0].buffer"},
                      BadGltf{"accessor_view_index.gltf", "accessors[0].bufferView"},
                      BadGltf{"negative_offset.gltf", "bufferViews[0].byteOffset"},
                      BadGltf{"deep_extras.gltf", "nested deeper than 64"},
                      BadGltf{"zero_scale.gltf", "singular transform"},
                      BadGltf{"huge_scale.gltf", "a huge scale"},
                      BadGltf{"number_overflow.gltf", "number overflow parsing '1E584'"}),
    [](const ::testing::TestParamInfo<BadGltf>& info) {
      std::string n = info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(GltfLoaderTest, MissingFileAndWrongExtension) {
  EXPECT_THROW(LoadGltfAsset(Corpus("does_not_exist.gltf")), InputError);
  EXPECT_THROW(LoadGltfAsset(Corpus("tri.bin")), InputError);
}

}  // namespace
}  // namespace silbench::sim::render
