// How the litchi rig draws its fruits, the clusters' rachis and the orchard's ground and sky in
// the real look (the scene's `look: real`, the default; private to sim/src): each fruit a body of
// one of three shapes (litchi_skin.h) along its pedicel, of a length over width drawn per fruit,
// with a plated, mottled and glossy skin of its class; the rachis woody and tapering; the ground
// grass and leaf litter, the sky a gradient with clouds, and the sun's disc on the sky where it
// stands beyond the row. The reference look (`look: reference`) is litchi_rig.cc's own.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "silbench/sim/render/renderer.h"

namespace silbench::sim {

// A draw item of `asset` at X_WA, its colour, instance id and whether it casts the sun's shadow.
render::DrawItem MakeItem(int asset, const Eigen::Matrix4d& X_WA, const Eigen::Vector3d& color,
                          std::uint16_t id, bool shadow);

// Draw items appended with their triangles counted.
struct ItemSink {
  std::vector<render::DrawItem>* items = nullptr;
  std::size_t* triangles = nullptr;

  render::DrawItem& Add(int asset, const Eigen::Matrix4d& X_WA, const Eigen::Vector3d& color,
                        std::uint16_t id, std::size_t triangles_of_asset, bool shadow) const;
};

// The real look's meshes and textures, made once for a rig's renderers: six fruits (three
// shapes, ripe and half-mature; their skins' seeds from the config's fruit_texture_variant), the
// ground and the sky (`box` is box.gltf, their mesh).
struct RealLookAssets {
  render::Asset fruit[3][2];  // [shape][ripe]
  render::Asset ground, sky;

  RealLookAssets(const LitchiRigConfig& config, const render::Asset& box);
};

// The assets of the config's fruit_texture_variant, made once per process (the same bytes as
// made anew; the ground's and sky's colours are the orchard's defaults, tinted per item; box.gltf
// is the same file for every rig). Thread-safe.
std::shared_ptr<const RealLookAssets> SharedRealLookAssets(const LitchiRigConfig& config,
                                                           const render::Asset& box);

// The real look's assets uploaded to one renderer.
class RealLook {
 public:
  RealLook() = default;
  // `disc` is a unit sphere (the sun's disc).
  RealLook(render::Renderer& renderer, const RealLookAssets& assets, const render::Asset& disc);

  // Fruit i of a cluster: its body along the pedicel (from `pedicel_top` to the fruit's centre),
  // its skin by its class, its own colour as a tint of its class's.
  void AddFruit(const FruitSpec& fruit, const Eigen::Isometry3d& pose,
                const Eigen::Vector3d& pedicel_top, std::uint16_t id, bool shadow,
                const ItemSink& sink) const;

  // The drawn diameter of main-stem segment k of n (the rachis tapers from 1.5 times its
  // diameter at the anchor to its own at the topmost fork), relative.
  static double RachisScale(int k, int n);

  // The orchard's ground and sky (their colours as tints of the orchard's defaults), and the
  // sun's disc for a camera at eye_W under `light`.
  void AddGroundAndSky(const Eigen::Vector3d& ground_color, const Eigen::Vector3d& sky_color,
                       const Eigen::Vector3d& eye_W, const render::Lighting& light,
                       const ItemSink& sink) const;

 private:
  int fruit_[3][2] = {{-1, -1}, {-1, -1}, {-1, -1}};  // [shape][ripe]
  std::size_t fruit_tris_ = 0;
  int ground_ = -1, sky_ = -1, disc_ = -1;
  std::size_t box_tris_ = 0, disc_tris_ = 0;
};

}  // namespace silbench::sim
