// The dataset's label machinery on drawn images: visibility rules, copy-cut, the PNG writer,
// COCO's compressed RLE and the procedural textures (the command itself: dataset_test.cc).
#include "silbench/experiments/dataset/dataset_labels.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "silbench/io/png_io.h"
#include "silbench/sim/render/procedural_texture.h"
#include "test_util.h"

namespace silbench::experiments {
namespace {

using silbench::testing::ScratchDir;

// Visibility rules on a drawn mask: cut by the border, fully occluded, below the threshold,
// flagged instead of dropped, a union of ids.
TEST(DatasetLabelsTest, BorderOcclusionAndThresholds) {
  IdImage mask(40, 30, 1);
  for (int y = 5; y < 15; ++y)
    for (int x = 0; x < 8; ++x) mask.at(x, y) = 1;  // touches the left border
  for (int y = 20; y < 22; ++y)
    for (int x = 20; x < 22; ++x) mask.at(x, y) = 2;  // 4 px of a large object
  for (int y = 10; y < 20; ++y)
    for (int x = 30; x < 35; ++x) mask.at(x, y) = 4;
  std::vector<LabelObject> objects(5);
  objects[0].ids = {1};
  objects[0].full_area_px = 160;  // half of it is outside the image
  objects[1].ids = {2};
  objects[1].full_area_px = 400;
  objects[2].ids = {3};  // not drawn: hidden
  objects[2].full_area_px = 50;
  objects[3].ids = {4};
  objects[3].full_area_px = 0;  // unknown area
  objects[4].class_id = 1;
  objects[4].ids = {1, 4};  // a union
  LabelPolicy policy;
  policy.min_visible_fraction = 0.1;
  policy.min_visible_pixels = 16;
  std::vector<Label> l = MakeLabels(mask, objects, policy);
  EXPECT_EQ(l[0].status, LabelStatus::kKept);
  EXPECT_TRUE(l[0].cut_by_border);
  EXPECT_DOUBLE_EQ(l[0].visible_fraction, 0.5);
  EXPECT_EQ(l[0].x0, 0);
  EXPECT_EQ(l[0].x1, 8);
  EXPECT_EQ(l[0].y0, 5);
  EXPECT_EQ(l[0].y1, 15);
  EXPECT_EQ(l[1].status, LabelStatus::kLowVisibility);
  EXPECT_EQ(l[2].status, LabelStatus::kOccluded);
  EXPECT_EQ(l[3].status, LabelStatus::kKept);
  EXPECT_DOUBLE_EQ(l[3].visible_fraction, 1.0);
  EXPECT_FALSE(l[3].cut_by_border);
  EXPECT_EQ(l[4].pixels, 80 + 50);
  EXPECT_EQ(l[4].x1, 35);
  policy.flag_low_visibility = true;
  l = MakeLabels(mask, objects, policy);
  EXPECT_EQ(l[1].status, LabelStatus::kFlagged);
  EXPECT_TRUE(l[1].Written());
  EXPECT_EQ(l[2].status, LabelStatus::kOccluded);  // nothing to flag
  EXPECT_FALSE(l[2].Written());
}

// Copy-cut paints grey and hides what it covers: labels made afterwards shrink or disappear.
TEST(DatasetLabelsTest, CopyCutDropsWhatItHides) {
  IdImage mask(40, 30, 1);
  ImageRgb8 rgb(40, 30, 3);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 20; ++x) mask.at(x, y) = x < 10 ? 1 : 2;
  std::vector<LabelObject> objects(2);
  objects[0].ids = {1};
  objects[0].full_area_px = 300;
  objects[1].ids = {2};
  objects[1].full_area_px = 300;
  CopyCut(&rgb, &mask, {{0, 0, 10, 30, 128}, {10, 0, 20, 28, 90}});
  EXPECT_EQ(rgb.at(5, 5, 1), 128);
  EXPECT_EQ(rgb.at(15, 5, 0), 90);
  LabelPolicy policy;
  policy.min_visible_fraction = 0.1;
  policy.min_visible_pixels = 5;
  const std::vector<Label> l = MakeLabels(mask, objects, policy);
  EXPECT_EQ(l[0].status, LabelStatus::kOccluded);
  EXPECT_EQ(l[1].pixels, 20);
  EXPECT_EQ(l[1].status, LabelStatus::kLowVisibility);  // 20 / 300 < 0.1
  EXPECT_EQ(l[1].y0, 28);
}

// The libdeflate PNG writer: libpng reads its files back sample for sample (16-bit samples
// big-endian, as PNG wants them).
TEST(DatasetLabelsTest, FastPngsReadBack) {
  const std::string dir = ScratchDir("dataset_png");
  ImageRgb8 rgb(37, 11, 3);
  Image<std::uint16_t> grey(37, 11, 1);
  for (std::size_t i = 0; i < rgb.data.size(); ++i)
    rgb.data[i] = static_cast<std::uint8_t>(i * 7 % 251);
  for (std::size_t i = 0; i < grey.data.size(); ++i)
    grey.data[i] = static_cast<std::uint16_t>(i * 977 % 65536);
  {
    std::ofstream(dir + "/a.png", std::ios::binary) << io::EncodePngRgb8(rgb);
    std::ofstream(dir + "/b.png", std::ios::binary) << io::EncodePngGray16(grey);
  }
  EXPECT_EQ(io::ReadPngRgb8(dir + "/a.png").data, rgb.data);
  EXPECT_EQ(io::ReadPngGray16(dir + "/b.png").data, grey.data);
  EXPECT_EQ(io::EncodePngRgb8(rgb), io::EncodePngRgb8(rgb));
}

// COCO's compressed RLE: hand-worked strings and round trips.
TEST(DatasetLabelsTest, CocoRleStrings) {
  EXPECT_EQ(CompressRle({3, 2}), "32");
  EXPECT_EQ(CompressRle({5, 1, 40, 2}), "51X11");  // 40 needs two groups; the 4th is 2 - 1
  const std::vector<std::uint32_t> runs{0, 17, 400000, 3, 2, 999, 1};
  EXPECT_EQ(DecompressRle(CompressRle(runs)), runs);
  IdImage mask(7, 5, 1);
  mask.at(2, 1) = mask.at(2, 2) = mask.at(3, 2) = 9;
  Label l;
  l.object.ids = {9};
  l.pixels = 3;
  l.x0 = 2;
  l.x1 = 4;
  l.y0 = 1;
  l.y1 = 3;
  // Column-major: columns 0-1 and row 0 of column 2 (11 zeros), rows 1-2 (on), rows 3-4 and
  // rows 0-1 of column 3 (4 zeros), row 2 (on), the rest (17 zeros).
  EXPECT_EQ(MaskRuns(mask, l), (std::vector<std::uint32_t>{11, 2, 4, 1, 17}));
  EXPECT_THROW(DecompressRle("5\x7f"), std::runtime_error);
}

// Procedural textures: the same variant gives the same bytes, variants differ, the values stay
// light enough that the item colour keeps its hue, and every pattern kind occurs.
TEST(DatasetLabelsTest, TextureVariantsAreSeeded) {
  const sim::render::TextureImage a = sim::render::ProceduralTexture(12345);
  EXPECT_EQ(a.rgba, sim::render::ProceduralTexture(12345).rgba);
  EXPECT_NE(a.rgba, sim::render::ProceduralTexture(12346).rgba);
  std::set<std::vector<std::uint8_t>> distinct;
  for (std::uint64_t v = 1; v <= 16; ++v) {
    const sim::render::TextureImage t = sim::render::ProceduralTexture(v, 32);
    ASSERT_EQ(t.rgba.size(), 32u * 32u * 4u);
    int lo = 255, hi = 0;
    for (std::size_t i = 0; i < t.rgba.size(); ++i) {
      if (i % 4 == 3) continue;
      lo = std::min<int>(lo, t.rgba[i]);
      hi = std::max<int>(hi, t.rgba[i]);
    }
    EXPECT_GE(lo, 115);
    EXPECT_GT(hi - lo, 10) << "variant " << v << " is flat";
    distinct.insert(t.rgba);
  }
  EXPECT_EQ(distinct.size(), 16u);
  sim::render::Asset box;
  box.primitives.resize(2);
  sim::render::ApplyTextureVariant(0, &box);
  EXPECT_TRUE(box.textures.empty());
  sim::render::ApplyTextureVariant(7, &box);
  ASSERT_EQ(box.textures.size(), 1u);
  EXPECT_EQ(box.primitives[1].texture, 0);
}

}  // namespace
}  // namespace silbench::experiments
