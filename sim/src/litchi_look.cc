#include "litchi_look.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "litchi_skin.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/orchard.h"
#include "silbench/sim/physics/cluster_config.h"
#include "silbench/sim/render/procedural_texture.h"

namespace silbench::sim {
namespace {

// The half-mature skin's own colour: green to yellow-green (orchards.md §5: light green and
// yellow-green before the red comes).
const Eigen::Vector3d kHalfMatureGreen(0.50, 0.60, 0.22);
const Eigen::Vector3d kRipePatch(0.66, 0.60, 0.26);  // the ripe skin's yellow-green patches

// The sun's glare on the sky: a saturated disc 1.5 degrees across (the sun itself is 0.53).
constexpr double kSunGlareDeg = 1.5;

// A key of the fruit from its spec alone (the cluster generator's draws stay as they were).
std::uint64_t FruitKey(const FruitSpec& f) {
  std::uint64_t key = 0x66727569;  // "frui"
  for (const double v : {f.centre_W.x(), f.centre_W.y(), f.centre_W.z(), f.diameter}) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    key = Mix64(key ^ bits);
  }
  return key;
}

render::Asset WithTexture(const render::Asset& mesh, render::TextureImage texture) {
  render::Asset a = mesh;
  a.textures.assign(1, std::move(texture));
  for (render::MeshPrimitive& p : a.primitives) {
    p.texture = 0;
    p.base_color = Eigen::Vector4f::Ones();
  }
  return a;
}

Eigen::Vector3d Ratio(const Eigen::Vector3d& c, const Eigen::Vector3d& nominal) {
  return c.cwiseQuotient(nominal.cwiseMax(Eigen::Vector3d::Constant(1e-3)));
}

}  // namespace

render::DrawItem MakeItem(int asset, const Eigen::Matrix4d& X_WA, const Eigen::Vector3d& color,
                          std::uint16_t id, bool shadow) {
  render::DrawItem it;
  it.asset = asset;
  it.X_WA = X_WA;
  it.color = color.cast<float>();
  it.instance_id = id;
  it.casts_shadow = shadow;
  return it;
}

render::DrawItem& ItemSink::Add(int asset, const Eigen::Matrix4d& X_WA,
                                const Eigen::Vector3d& color, std::uint16_t id,
                                std::size_t triangles_of_asset, bool shadow) const {
  *triangles += triangles_of_asset;
  items->push_back(MakeItem(asset, X_WA, color, id, shadow));
  return items->back();
}

RealLookAssets::RealLookAssets(const LitchiRigConfig& config, const render::Asset& box) {
  const ClusterConfig nominal;
  const std::uint64_t variant = config.fruit_texture_variant;
  for (int shape = 0; shape < kFruitShapes; ++shape) {
    for (int ripe = 0; ripe < 2; ++ripe) {
      const std::uint64_t seed = StreamSeed(variant, static_cast<std::uint64_t>(shape), ripe);
      fruit[shape][ripe] = ripe ? LitchiFruitAsset(static_cast<FruitShape>(shape), true,
                                                   nominal.fruit_color, kRipePatch, seed)
                                : LitchiFruitAsset(static_cast<FruitShape>(shape), false,
                                                   kHalfMatureGreen, nominal.fruit_color, seed);
    }
  }
  const OrchardConfig orchard;
  ground = WithTexture(box, GroundTexture(orchard.ground_color, variant));
  sky = WithTexture(box, SkyTexture(orchard.sky_color, variant));
}

std::shared_ptr<const RealLookAssets> SharedRealLookAssets(const LitchiRigConfig& config,
                                                           const render::Asset& box) {
  static std::mutex mutex;
  static std::map<std::uint64_t, std::shared_ptr<const RealLookAssets>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(config.fruit_texture_variant);
  if (it != cache.end()) return it->second;
  if (cache.size() >= 8) cache.clear();  // a dataset's views each draw a variant: keep few
  auto made = std::make_shared<const RealLookAssets>(config, box);
  cache.emplace(config.fruit_texture_variant, made);
  return made;
}

RealLook::RealLook(render::Renderer& renderer, const RealLookAssets& assets,
                   const render::Asset& disc) {
  for (int shape = 0; shape < kFruitShapes; ++shape) {
    for (int ripe = 0; ripe < 2; ++ripe) {
      fruit_[shape][ripe] = renderer.AddAsset(assets.fruit[shape][ripe]);
    }
  }
  fruit_tris_ = assets.fruit[0][0].TriangleCount();
  ground_ = renderer.AddAsset(assets.ground);
  sky_ = renderer.AddAsset(assets.sky);
  box_tris_ = assets.ground.TriangleCount();
  disc_ = renderer.AddAsset(disc);
  disc_tris_ = disc.TriangleCount();
}

void RealLook::AddFruit(const FruitSpec& f, const Eigen::Isometry3d& pose,
                        const Eigen::Vector3d& pedicel_top, std::uint16_t id, bool shadow,
                        const ItemSink& sink) const {
  const std::uint64_t key = FruitKey(f);
  const int shape = static_cast<int>(Mix64(key) % kFruitShapes);
  const double elongation =
      FruitElongation(static_cast<FruitShape>(shape), render::Hash01(key + 1));
  const double roll = 2.0 * kPi * render::Hash01(key + 2);
  // The body's +z (its stalk end) towards the pedicel.
  const Eigen::Vector3d centre = pose.translation();
  Eigen::Vector3d up = pedicel_top - centre;
  up = up.norm() > 1e-9 ? up.normalized() : Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix() *
      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double width = f.diameter * std::cbrt(1.0 / elongation);
  const double length = width * elongation;  // width^2 length = diameter^3
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.block<3, 3>(0, 0) = R * Eigen::Vector3d(width, width, length).cwiseProduct(f.axes).asDiagonal();
  X.block<3, 1>(0, 3) = centre;
  const ClusterConfig nominal;
  const Eigen::Vector3d tint =
      Ratio(f.color, f.mature ? nominal.fruit_color : nominal.half_mature_color);
  sink.Add(fruit_[shape][f.mature ? 1 : 0], X, tint, id, fruit_tris_, shadow);
}

double RealLook::RachisScale(int k, int n) {
  return n <= 1 ? 1.5 : 1.5 - 0.5 * static_cast<double>(k) / (n - 1);
}

void RealLook::AddGroundAndSky(const Eigen::Vector3d& ground_color,
                               const Eigen::Vector3d& sky_color, const Eigen::Vector3d& eye_W,
                               const render::Lighting& light, const ItemSink& sink) const {
  const OrchardConfig nominal;
  // The ground: 80 m square, its texture tiled every 2 m.
  Eigen::Matrix4d ground = Eigen::Matrix4d::Identity();
  ground.block<3, 3>(0, 0) = Eigen::Vector3d(80.0, 80.0, 0.1).asDiagonal();
  ground.block<3, 1>(0, 3) = Eigen::Vector3d(0.0, 30.0, -0.05);
  sink.Add(ground_, ground, Ratio(ground_color, nominal.ground_color), kSceneryInstanceId,
           box_tris_, false)
      .uv_scale = Eigen::Vector2f(40.0f, 40.0f);
  // The sky: a wall 45 m ahead from the horizon (z = 0, where the ground hides what is below) to
  // 40 m up, its texture twice across.
  constexpr double kSkyY = 45.0, kSkyTop = 40.0;
  Eigen::Matrix4d sky = Eigen::Matrix4d::Identity();
  sky.block<3, 3>(0, 0) = Eigen::Vector3d(160.0, 0.1, kSkyTop).asDiagonal();
  sky.block<3, 1>(0, 3) = Eigen::Vector3d(0.0, kSkyY, 0.5 * kSkyTop);
  sink.Add(sky_, sky, Ratio(sky_color, nominal.sky_color), 0, box_tris_, false).uv_scale =
      Eigen::Vector2f(2.0f, 1.0f);
  // The sun where its direction meets the sky in front of the camera: beyond the row, it can
  // stand behind the canopy (a disc at the sky's distance, as seen from the eye).
  const Eigen::Vector3d to_sun = -light.sun_direction_W.cast<double>().normalized();
  if (to_sun.y() <= 1e-6) return;
  const double t = (kSkyY - 0.2 - eye_W.y()) / to_sun.y();
  const Eigen::Vector3d p = eye_W + t * to_sun;
  if (t <= 0.0 || p.z() <= 0.0 || p.z() >= kSkyTop) return;
  const double d = 2.0 * t * std::tan(0.5 * kSunGlareDeg * kPi / 180.0);
  Eigen::Matrix4d sun = Eigen::Matrix4d::Identity();
  sun.block<3, 3>(0, 0) = Eigen::Vector3d(d, 0.01, d).asDiagonal();
  sun.block<3, 1>(0, 3) = p;
  // Far brighter than anything lit: the brightest value a render holds.
  sink.Add(disc_, sun, 50.0 * light.sun_color.cast<double>(), 0, disc_tris_, false);
}

}  // namespace silbench::sim
