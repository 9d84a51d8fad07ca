// The litchi's real look (the scene's `look: real`, sim/src/litchi_look.h): the renderer's relief
// bends the light per pixel and its gloss adds a highlight only where the sun lights the surface;
// ripe fruit is red with yellow-green patches, half-mature fruit green with a red blush, the
// rachis woody and thicker than a stalk; the sun's disc stands on the orchard's sky where its
// direction meets it; and `look: reference` draws the plants as before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/core/statistics.h"
#include "silbench/core/units.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "silbench/sim/render/renderer.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

using render::Asset;
using render::DrawItem;
using render::Lighting;
using render::Renderer;
using render::RenderOutput;

Asset Sphere() {
  return render::LoadGltfAsset(silbench::testing::SourceDir() + "/assets/fruit.gltf");
}

// A height map of square bumps, 8 x 8 over the texture.
render::TextureImage Bumps() {
  render::TextureImage t;
  t.width = t.height = 64;
  t.rgba.assign(64 * 64 * 4, 255);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) t.rgba[(y * 64 + x) * 4 + c] = ((x / 4 + y / 4) % 2) ? 255 : 0;
  return t;
}

// The sphere seen from -y under a sun from the upper left front; untextured, grey.
RenderOutput DrawSphere(float relief_height, float specular, const Eigen::Vector3f& sun_dir) {
  Asset a = Sphere();
  render::MeshPrimitive& p = a.primitives.front();
  p.texture = -1;
  a.textures.assign(1, Bumps());
  p.relief_texture = relief_height > 0 ? 0 : -1;
  p.relief_height = relief_height;
  p.specular = specular;
  p.shininess = 24.0f;
  Renderer r(160, 120);
  const int h = r.AddAsset(a);
  CameraModel cam;
  cam.intrinsics = IntrinsicsFromHfov(160, 120, 30.0);
  cam.X_WC = LookAt({0, -3, 0}, {0, 0, 0}, Eigen::Vector3d::UnitZ());
  std::vector<DrawItem> items(1);
  items[0].asset = h;
  items[0].color = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
  items[0].instance_id = 7;
  Lighting light;
  light.sun_direction_W = sun_dir;
  light.ambient = Eigen::Vector3f::Constant(0.2f);
  RenderOutput out;
  r.Render(cam, 0.05, 20, items, light, {}, &out);
  return out;
}

// Values of channel 0 where the sphere is drawn.
std::vector<double> SpherePixels(const RenderOutput& o) {
  std::vector<double> v;
  for (std::size_t i = 0; i < o.ids.data.size(); ++i)
    if (o.ids.data[i] == 7) v.push_back(o.rgb.data[3 * i]);
  return v;
}

TEST(LitchiLookTest, ReliefBendsTheLightPerPixelAndLeavesDepthAndIds) {
  const Eigen::Vector3f sun(0.5f, 0.6f, -0.6f);
  const RenderOutput smooth = DrawSphere(0.0f, 1e-6f, sun), bumpy = DrawSphere(0.02f, 1e-6f, sun);
  EXPECT_TRUE(smooth.ids.data == bumpy.ids.data);
  EXPECT_TRUE(smooth.depth.data == bumpy.depth.data);
  const std::vector<double> a = SpherePixels(smooth), b = SpherePixels(bumpy);
  ASSERT_GT(a.size(), 1500u);
  // Neighbouring pixels of the bumpy sphere differ far more than the smooth one's gradient.
  const auto roughness = [](const RenderOutput& o) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < o.rgb.height; ++y)
      for (int x = 1; x < o.rgb.width; ++x)
        if (o.ids.data[o.ids.Index(x, y)] == 7 && o.ids.data[o.ids.Index(x - 1, y)] == 7) {
          sum += std::abs(o.rgb.data[o.rgb.Index(x, y)] - o.rgb.data[o.rgb.Index(x - 1, y)]);
          ++n;
        }
    return sum / n;
  };
  EXPECT_GT(roughness(bumpy), 3.0 * roughness(smooth) + 1.0);
  EXPECT_NEAR(Mean(b), Mean(a), 0.15 * Mean(a));  // it moves light around, it adds none
}

TEST(LitchiLookTest, GlossAddsAHighlightOnlyWhereTheSunLights) {
  const Eigen::Vector3f front(0.2f, 1.0f, -0.3f);  // from behind the camera
  const std::vector<double> matte = SpherePixels(DrawSphere(0.0f, 1e-6f, front));
  const std::vector<double> glossy = SpherePixels(DrawSphere(0.0f, 0.4f, front));
  EXPECT_GT(*std::max_element(glossy.begin(), glossy.end()),
            *std::max_element(matte.begin(), matte.end()) + 40.0);
  const Eigen::Vector3f behind(0.0f, -1.0f, 0.0f);  // lights only the far side
  EXPECT_EQ(SpherePixels(DrawSphere(0.0f, 1e-6f, behind)),
            SpherePixels(DrawSphere(0.0f, 0.4f, behind)));
}

struct Lab {
  bench::LitchiBenchConfig config;
  ClusterSpec spec;
  ClusterSnapshot pose;
  ClusterTruth truth;
};

Lab LabCluster(double half_mature_fraction) {
  Lab s;
  s.config.rig.assets_dir = silbench::testing::SourceDir() + "/assets";
  s.config.rig.stereo.camera.imaging = render::Imaging::kIdeal;
  s.config.rig.stereo.camera.rgb_noise_std = 0.0;
  s.config.world.cluster.half_mature_fraction = half_mature_fraction;
  s.config.world.cluster.fruits_min = 8;
  s.config.world.cluster.fruits_max = 10;
  s.spec = GenerateCluster(s.config.world.cluster, 4);
  ClusterWorld world(s.config.world, s.spec, s.config.seed);
  world.Settle();
  s.pose = world.Snapshot();
  s.truth = world.Truth();
  return s;
}

struct FruitColours {
  int ripe = 0, ripe_yellow = 0, half = 0, half_green = 0, half_red = 0;
  int stem_pixels = 0;
};

FruitColours Colours(LitchiLook look, const Lab& s) {
  LitchiRigConfig rig = s.config.rig;
  rig.look = look;
  LitchiRig r(rig, s.config.seed);
  const StereoFrame f = r.RenderStereo(s.spec, s.pose, s.truth, 1);
  FruitColours c;
  const IdImage& ids = f.left_truth.ids;
  for (std::size_t i = 0; i < ids.data.size(); ++i) {
    const int id = ids.data[i];
    const double R = f.left.data[3 * i], G = f.left.data[3 * i + 1];
    if (id == kStemInstanceId) ++c.stem_pixels;
    if (id < 1 || id > static_cast<int>(s.spec.fruits.size())) continue;
    if (s.spec.fruits[static_cast<std::size_t>(id - 1)].mature) {
      ++c.ripe;
      if (G > 0.6 * R) ++c.ripe_yellow;
    } else {
      ++c.half;
      if (G > R) ++c.half_green;
      if (R > 1.6 * G) ++c.half_red;
    }
  }
  return c;
}

TEST(LitchiLookTest, RipeFruitIsMottledHalfMatureGreenWithABlushAndTheRachisWoody) {
  const Lab s = LabCluster(0.4);
  int half = 0;
  for (const FruitSpec& f : s.spec.fruits) half += f.mature ? 0 : 1;
  ASSERT_GE(half, 2);
  ASSERT_LT(half, static_cast<int>(s.spec.fruits.size()));
  const FruitColours real = Colours(LitchiLook::kReal, s);
  const FruitColours reference = Colours(LitchiLook::kReference, s);
  ASSERT_GT(real.ripe, 2000);
  ASSERT_GT(real.half, 500);
  const double yellow = static_cast<double>(real.ripe_yellow) / real.ripe;
  EXPECT_GT(yellow, 0.02);  // patches...
  EXPECT_LT(yellow, 0.35);  // ...on a red fruit
  EXPECT_LT(static_cast<double>(reference.ripe_yellow) / reference.ripe, 0.01);
  EXPECT_GT(static_cast<double>(real.half_green) / real.half, 0.5);  // green to yellow-green
  EXPECT_GT(static_cast<double>(real.half_red) / real.half, 0.03);   // with a red blush
  EXPECT_EQ(reference.half_green, 0);                                // the ochre of before
  EXPECT_GT(real.stem_pixels, reference.stem_pixels);                // the rachis tapers from 1.5 x
}

TEST(LitchiLookTest, TheSunsDiscStandsOnTheSkyWhereItsDirectionMeetsIt) {
  ClusterWorldConfig world;
  world.cluster.fruits_min = 3;
  world.cluster.fruits_max = 4;
  OrchardConfig orchard;
  orchard.enabled = true;
  orchard.clusters = 1;
  orchard.compound_leaves = 10;
  orchard.background_trees = 0;
  LitchiStage stage(world, orchard, 3);
  stage.Settle();
  const double elevation = 8.0 * kPi / 180.0;
  for (const LitchiLook look : {LitchiLook::kReal, LitchiLook::kReference}) {
    LitchiRigConfig rig;
    rig.assets_dir = silbench::testing::SourceDir() + "/assets";
    rig.look = look;
    rig.rgbd.camera.imaging = render::Imaging::kIdeal;
    rig.rgbd.camera.rgb_noise_std = 0.0;
    rig.rgbd.position = Eigen::Vector3d(8.0, -0.6, 1.3);  // beside the tree: open sky ahead
    // The sun ahead, 8 degrees up, shining towards the camera.
    rig.lighting.sun_direction = -Eigen::Vector3d(0.0, std::cos(elevation), std::sin(elevation));
    LitchiRig r(rig, 1);
    const RgbdFrame f = r.RenderRgbd(stage.Scene(), 1);
    const CameraIntrinsics& k = f.camera.intrinsics;
    const int x = static_cast<int>(std::lround(k.cx));
    const int y = static_cast<int>(std::lround(k.cy - k.fy * std::tan(elevation)));
    const auto value = [&](int px, int py) {
      const std::size_t i = f.rgb.Index(px, py);
      return std::min({f.rgb.data[i], f.rgb.data[i + 1], f.rgb.data[i + 2]});
    };
    if (look == LitchiLook::kReal) {
      EXPECT_GE(value(x, y), 250) << "the sun's disc";
    } else {
      EXPECT_LT(value(x, y), 240) << "no sun on the flat sky";
    }
    EXPECT_LT(value(x + 120, y), 240) << "the sky beside it";
  }
}

}  // namespace
}  // namespace silbench::sim
