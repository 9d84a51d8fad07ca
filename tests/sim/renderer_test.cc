// The renderer itself: the cached static layer is exact, shadows darken their receivers once,
// and frames drawn in bands of rows (blur sub-frames, a rolling shutter's bands, each culled to
// its rows) give the whole frame's bytes.
#include "silbench/sim/render/renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/sim/render/gltf_asset.h"
#include "test_util.h"

namespace silbench::sim::render {
namespace {

Asset ProjectAsset(const char* name) {
  return LoadGltfAsset(silbench::testing::SourceDir() + "/assets/" + name);
}

// A 320x240 camera, 80 degrees wide, at `eye` looking at `target`.
CameraModel SmallCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  CameraModel cam;
  cam.intrinsics = IntrinsicsFromHfov(320, 240, 80.0);
  cam.X_WC = LookAt(eye, target, Eigen::Vector3d::UnitZ());
  return cam;
}

// Drawing static scenery once and copying it must give exactly the pixels of drawing it every
// time, including after the static items change.
TEST(RendererTest, CachedStaticLayerIsExact) {
  const Asset box = ProjectAsset("box.gltf"), belt = ProjectAsset("belt.gltf");
  const CameraModel cam = SmallCamera({0.3, -2, 1}, {0, 0, 0.5});
  Renderer cached(320, 240);
  Renderer fresh(320, 240);
  const int box_c = cached.AddAsset(box), belt_c = cached.AddAsset(belt);
  const int box_f = fresh.AddAsset(box), belt_f = fresh.AddAsset(belt);
  ASSERT_EQ(box_c, box_f);
  ASSERT_EQ(belt_c, belt_f);
  Lighting light;
  for (int frame = 0; frame < 4; ++frame) {
    std::vector<DrawItem> items(3);
    items[0].asset = belt_c;  // moving: texture offset changes
    items[0].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(2, 0.5, 0.2).asDiagonal();
    items[0].uv_offset = Eigen::Vector2f(0.1f * frame, 0);
    items[0].instance_id = 3;
    items[1].asset = box_c;  // wall, static; moves once at frame 2
    items[1].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(6, 0.1, 3).asDiagonal();
    items[1].X_WA(1, 3) = frame < 2 ? 1.0 : 1.3;
    items[1].is_static = true;
    items[2].asset = box_c;  // floor, static
    items[2].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(6, 6, 0.1).asDiagonal();
    items[2].X_WA(2, 3) = -0.15;
    items[2].color = Eigen::Vector3f(0.4f, 0.5f, 0.3f);
    items[2].is_static = true;
    std::vector<DrawItem> all_dynamic = items;
    for (DrawItem& i : all_dynamic) i.is_static = false;
    RenderOutput a, b;
    cached.Render(cam, 0.05, 20, items, light, {}, &a);
    fresh.Render(cam, 0.05, 20, all_dynamic, light, {}, &b);
    EXPECT_TRUE(a.rgb.data == b.rgb.data) << "frame " << frame;
    EXPECT_TRUE(a.depth.data == b.depth.data) << "frame " << frame;
    EXPECT_TRUE(a.ids.data == b.ids.data) << "frame " << frame;
    EXPECT_GT(std::count(a.ids.data.begin(), a.ids.data.end(), 3), 1000);
  }
}

// A box standing on a floor casts the sun's shadow where the sun's ray through it meets the
// floor: there the floor's value is its unshadowed value times ambient / (ambient + sun *
// lambert), once (not squared); elsewhere, and in depth and ids, nothing changes. The cached
// static floor stays exact while the box moves, and a band covers the shadow too.
TEST(RendererTest, ShadowsDarkenTheReceiverOnceAndKeepTheStaticLayerExact) {
  const Asset box = ProjectAsset("box.gltf");
  const CameraModel cam = SmallCamera({1.2, -0.8, 2.5}, {0, 0.3, 0});
  Renderer cached(320, 240), fresh(320, 240);
  const int a = cached.AddAsset(box);
  ASSERT_EQ(fresh.AddAsset(box), a);
  Lighting light;
  light.sun_direction_W = Eigen::Vector3f(0.0f, 1.0f, -1.0f);  // 45 degrees, away from the camera
  light.sun_color = Eigen::Vector3f(0.8f, 0.8f, 0.8f);
  light.ambient = Eigen::Vector3f(0.3f, 0.3f, 0.3f);
  Lighting shadowed = light;
  shadowed.shadow_receivers.push_back(
      {Eigen::Vector4d(0, 0, 1, 0),
       {Eigen::Vector4d(0, 1, 0, 2.0), Eigen::Vector4d(0, -1, 0, 2.0)}});
  auto items_at = [&](double x) {
    std::vector<DrawItem> items(2);
    items[0].asset = a;  // a 0.2 x 0.2 x 0.5 box standing on the floor at (x, 0)
    items[0].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(0.2, 0.2, 0.5).asDiagonal();
    items[0].X_WA.block<3, 1>(0, 3) = Eigen::Vector3d(x, 0, 0.25);
    items[0].instance_id = 1;
    items[0].casts_shadow = true;
    items[1].asset = a;  // the floor, top at z = 0, static
    items[1].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(6, 6, 0.1).asDiagonal();
    items[1].X_WA(2, 3) = -0.05;
    items[1].color = Eigen::Vector3f(0.9f, 0.9f, 0.9f);
    items[1].is_static = true;
    return items;
  };
  RenderOutput lit, dark;
  cached.Render(cam, 0.05, 20, items_at(0.0), light, {}, &lit);
  cached.Render(cam, 0.05, 20, items_at(0.0), shadowed, {}, &dark);
  EXPECT_TRUE(lit.depth.data == dark.depth.data);
  EXPECT_TRUE(lit.ids.data == dark.ids.data);
  // The floor point (0, 0.35, 0): the ray to the sun rises 45 degrees through the box's face.
  const auto uv_in = cam.ProjectWorld(Eigen::Vector3d(0.0, 0.35, 0.0));
  const auto uv_out = cam.ProjectWorld(Eigen::Vector3d(0.5, 0.35, 0.0));
  ASSERT_TRUE(uv_in && uv_out);
  const int xi = static_cast<int>(uv_in->x()), yi = static_cast<int>(uv_in->y());
  ASSERT_EQ(dark.ids.at(xi, yi), 0);  // the floor, not the box
  const double lambert = 1.0 / std::sqrt(2.0);
  const double factor = 0.3 / (0.3 + 0.8 * lambert);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(dark.rgb.at(xi, yi, c), lit.rgb.at(xi, yi, c) * factor, 1.5) << c;
  }
  const int xo = static_cast<int>(uv_out->x()), yo = static_cast<int>(uv_out->y());
  EXPECT_EQ(dark.rgb.at(xo, yo, 0), lit.rgb.at(xo, yo, 0));
  // The box moves; the cached floor layer never holds a shadow.
  for (int frame = 1; frame < 4; ++frame) {
    const std::vector<DrawItem> items = items_at(0.1 * frame);
    std::vector<DrawItem> all_dynamic = items;
    for (DrawItem& i : all_dynamic) i.is_static = false;
    RenderOutput x, y;
    cached.Render(cam, 0.05, 20, items, shadowed, {}, &x);
    fresh.Render(cam, 0.05, 20, all_dynamic, shadowed, {}, &y);
    EXPECT_TRUE(x.rgb.data == y.rgb.data) << "frame " << frame;
    // Every shadowed pixel lies in the band of rows that a blur sub-frame redraws.
    RenderOutput plain;
    cached.Render(cam, 0.05, 20, items, light, {}, &plain);
    const RowBand band = cached.DynamicRows(cam, 0.05, items, shadowed);
    for (int v = 0; v < 240; ++v) {
      for (int u = 0; u < 320 && (v < band.begin || v >= band.end); ++u) {
        ASSERT_EQ(x.rgb.at(u, v, 0), plain.rgb.at(u, v, 0)) << u << "," << v;
      }
    }
  }
}

// A blur sub-frame drawn only in the rows of the moving items gives exactly the pixels of a
// whole render there, and the moving items never reach outside those rows.
TEST(RendererTest, RowBandRenderMatchesTheWholeFrame) {
  const Asset box = ProjectAsset("box.gltf"), belt = ProjectAsset("belt.gltf");
  const CameraModel cam = SmallCamera({0.3, -2, 0.6}, {0, 0, 0.3});
  Renderer r(320, 240);
  const int box_a = r.AddAsset(box), belt_a = r.AddAsset(belt);
  Lighting light;
  auto items_at = [&](int frame) {
    std::vector<DrawItem> items(3);
    items[0].asset = belt_a;  // moving belt
    items[0].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(4, 0.5, 0.05).asDiagonal();
    items[0].uv_offset = Eigen::Vector2f(0.07f * frame, 0);
    items[0].instance_id = 1;
    items[1].asset = box_a;  // moving box on it
    items[1].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(0.1, 0.1, 0.3).asDiagonal();
    items[1].X_WA.block<3, 1>(0, 3) = Eigen::Vector3d(-0.3 + 0.05 * frame, 0, 0.18);
    items[1].instance_id = 2;
    items[2].asset = box_a;  // wall, static
    items[2].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(6, 0.1, 3).asDiagonal();
    items[2].X_WA(1, 3) = 1.0;
    items[2].color = Eigen::Vector3f(0.6f, 0.6f, 0.7f);
    items[2].is_static = true;
    return items;
  };
  RenderOutput whole0;
  r.Render(cam, 0.05, 20, items_at(0), light, {}, &whole0);
  for (int frame = 1; frame < 4; ++frame) {
    const std::vector<DrawItem> items = items_at(frame);
    const RowBand band = r.DynamicRows(cam, 0.05, items);
    ASSERT_GT(band.end - band.begin, 10);
    ASSERT_LT(band.end - band.begin, 200);
    RenderOutput whole;
    r.Render(cam, 0.05, 20, items, light, {}, &whole);
    // Moving items (ids 1, 2) only inside the band.
    int outside = 0;
    for (int y = 0; y < 240; ++y) {
      if (y >= band.begin && y < band.end) continue;
      for (int x = 0; x < 320; ++x) outside += whole.ids.at(x, y) != 0;
    }
    EXPECT_EQ(outside, 0) << "frame " << frame;
    RenderOutput part;
    part.rgb = whole0.rgb;  // rows outside the band keep what they held
    RenderRequest req{true, false, false, band};
    r.Render(cam, 0.05, 20, items, light, req, &part);
    const std::size_t row = 320 * 3;
    for (int y = 0; y < 240; ++y) {
      const ImageRgb8& expect = (y >= band.begin && y < band.end) ? whole.rgb : whole0.rgb;
      EXPECT_TRUE(std::equal(part.rgb.data.begin() + static_cast<long>(y * row),
                             part.rgb.data.begin() + static_cast<long>((y + 1) * row),
                             expect.data.begin() + static_cast<long>(y * row)))
          << "frame " << frame << " row " << y;
    }
  }
}

// A frame drawn band by band (as a rolling shutter draws it; each band leaves out what cannot
// reach its rows) is the whole frame, colour, depth and ids, shadows included: boxes all over
// the image, some across band edges, each casting a shadow on the floor.
TEST(RendererTest, BandsThatCullTheirItemsTileTheWholeFrame) {
  const Asset box = ProjectAsset("box.gltf");
  const CameraModel cam = SmallCamera({0.4, -2.2, 1.6}, {0, 0.2, 0.2});
  Renderer r(320, 240);
  const int a = r.AddAsset(box);
  Lighting light;
  light.sun_direction_W = Eigen::Vector3f(0.3f, 1.0f, -1.0f);
  light.sun_color = Eigen::Vector3f(0.8f, 0.8f, 0.8f);
  light.ambient = Eigen::Vector3f(0.3f, 0.3f, 0.3f);
  light.shadow_receivers.push_back(
      {Eigen::Vector4d(0, 0, 1, 0),
       {Eigen::Vector4d(0, 1, 0, 3.0), Eigen::Vector4d(0, -1, 0, 3.0)}});
  std::vector<DrawItem> items(1);
  items[0].asset = a;  // the floor, top at z = 0
  items[0].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(8, 8, 0.1).asDiagonal();
  items[0].X_WA(2, 3) = -0.05;
  for (int i = 0; i < 36; ++i) {
    DrawItem b;
    b.asset = a;
    const double h = 0.05 + 0.03 * (i % 7);
    const Eigen::AngleAxisd turn(0.4 * i, Eigen::Vector3d::UnitZ());
    b.X_WA.block<3, 3>(0, 0) = turn.toRotationMatrix() * Eigen::Vector3d(0.1, 0.1, h).asDiagonal();
    b.X_WA.block<3, 1>(0, 3) =
        Eigen::Vector3d(-0.9 + 0.3 * (i % 6), -0.6 + 0.35 * (i / 6), 0.04 * (i % 5) + 0.5 * h);
    b.instance_id = static_cast<std::uint16_t>(i + 1);
    b.casts_shadow = true;
    b.color = Eigen::Vector3f(0.9f, 0.3f + 0.02f * i, 0.2f);
    items.push_back(b);
  }
  RenderOutput whole;
  r.Render(cam, 0.05, 20, items, light, {}, &whole);
  ASSERT_GT(std::count_if(whole.ids.data.begin(), whole.ids.data.end(),
                          [](std::uint16_t id) { return id > 0; }),
            2000);
  for (int bands : {2, 7, 32}) {
    RenderOutput tiled;
    tiled.rgb = ImageRgb8(320, 240, 3);
    tiled.depth = DepthImage(320, 240, 1);
    tiled.ids = IdImage(320, 240, 1);
    for (int b = 0; b < bands; ++b) {
      RenderRequest req{true, true, true, {b * 240 / bands, (b + 1) * 240 / bands}};
      r.Render(cam, 0.05, 20, items, light, req, &tiled);
    }
    EXPECT_TRUE(tiled.rgb.data == whole.rgb.data) << bands << " bands";
    EXPECT_TRUE(tiled.depth.data == whole.depth.data) << bands << " bands";
    EXPECT_TRUE(tiled.ids.data == whole.ids.data) << bands << " bands";
  }
}

// A band renders depth and ids too, into the rows of full-size images; with
// whole_if_static_redrawn a changed static layer (new lighting) makes it a whole frame.
TEST(RendererTest, RowBandOfAllImagesAndWholeFrameWhenTheStaticLayerChanges) {
  const Asset box = ProjectAsset("box.gltf");
  const CameraModel cam = SmallCamera({0.3, -2, 0.6}, {0, 0, 0.3});
  Renderer r(320, 240);
  const int box_a = r.AddAsset(box);
  auto items_at = [&](double x) {
    std::vector<DrawItem> items(2);
    items[0].asset = box_a;  // moving box
    items[0].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(0.1, 0.1, 0.3).asDiagonal();
    items[0].X_WA.block<3, 1>(0, 3) = Eigen::Vector3d(x, 0, 0.18);
    items[0].instance_id = 2;
    items[1].asset = box_a;  // wall, static
    items[1].X_WA.block<3, 3>(0, 0) = Eigen::Vector3d(6, 0.1, 3).asDiagonal();
    items[1].X_WA(1, 3) = 1.0;
    items[1].is_static = true;
    return items;
  };
  Lighting light;
  RenderOutput part, whole;
  EXPECT_EQ(r.Render(cam, 0.05, 20, items_at(-0.3), light, {}, &part).end, 240);
  const std::vector<DrawItem> next = items_at(-0.25);
  const RowBand band = r.DynamicRows(cam, 0.05, next);
  ASSERT_GT(band.end - band.begin, 10);
  RenderRequest req{true, true, true, band};
  req.whole_if_static_redrawn = true;
  const RowBand drawn = r.Render(cam, 0.05, 20, next, light, req, &part);
  EXPECT_EQ(drawn.begin, band.begin);
  EXPECT_EQ(drawn.end, band.end);
  r.Render(cam, 0.05, 20, next, light, {}, &whole);
  EXPECT_TRUE(part.rgb.data == whole.rgb.data);
  EXPECT_TRUE(part.depth.data == whole.depth.data);
  EXPECT_TRUE(part.ids.data == whole.ids.data);
  // Brighter light: the static layer is drawn anew, and so is the whole frame.
  light.ambient *= 1.5f;
  const RowBand again = r.Render(cam, 0.05, 20, items_at(-0.2), light, req, &part);
  EXPECT_EQ(again.begin, 0);
  EXPECT_EQ(again.end, 240);
  r.Render(cam, 0.05, 20, items_at(-0.2), light, {}, &whole);
  EXPECT_TRUE(part.rgb.data == whole.rgb.data);
  EXPECT_TRUE(part.ids.data == whole.ids.data);
}

}  // namespace
}  // namespace silbench::sim::render
