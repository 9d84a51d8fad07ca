#include "silbench/sim/litchi_rig.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"
#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/procedural_texture.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/render/sensor_noise.h"
#include "stage_lighting.h"

namespace silbench::sim {
namespace {

constexpr std::uint64_t kStereoErrorStream = 0x63616c65;  // "cale"

// Unit-cylinder (z from -0.5 to 0.5, diameter 1) placed from a to b with diameter d.
Eigen::Matrix4d CylinderBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double d) {
  const Eigen::Vector3d axis = b - a;
  const double len = std::max(axis.norm(), 1e-6);
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / len).toRotationMatrix();
  X.block<3, 3>(0, 0) = R * Eigen::Vector3d(d, d, len).asDiagonal();
  X.block<3, 1>(0, 3) = 0.5 * (a + b);
  return X;
}

// A camera at `p` looking along +y (x right, y down in the image: OpenCV axes).
Eigen::Isometry3d LookingAlongY(const Eigen::Vector3d& p) {
  return LookAt(p, p + Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
}

}  // namespace

struct LitchiRig::Impl {
  LitchiRigConfig config;
  std::unique_ptr<render::Renderer> own_stereo, own_rgbd;
  render::Renderer& stereo_renderer;
  render::Renderer& rgbd_renderer;
  render::Lighting lighting;
  int fruit_asset[2] = {0, 0}, stem_asset[2] = {0, 0}, leaf_asset[2] = {0, 0},
      box_asset[2] = {0, 0};
  CameraModel left, right, rgbd;
  CameraModel right_as_built;  // right with the mounting error, drawn once from the rig seed
  int board_asset = -1;        // the calibration checkerboard (stereo renderer), made on demand
  render::NoiseBank stereo_noise, rgbd_noise;
  std::size_t last_triangles = 0;
  std::size_t fruit_tris = 0, stem_tris = 0, leaf_tris = 0, box_tris = 0;

  static render::Asset Load(const LitchiRigConfig& c, const char* name) {
    return render::LoadGltfAsset((std::filesystem::path(c.assets_dir) / name).string());
  }

  Impl(const LitchiRigConfig& c, std::uint64_t seed, render::Renderer* shared_stereo,
       render::Renderer* shared_rgbd)
      : config(c),
        own_stereo(shared_stereo ? nullptr
                                 : std::make_unique<render::Renderer>(
                                       c.stereo.width, c.stereo.height, c.gl_backend)),
        own_rgbd(shared_rgbd ? nullptr
                             : std::make_unique<render::Renderer>(c.rgbd.width, c.rgbd.height,
                                                                  c.gl_backend)),
        stereo_renderer(shared_stereo ? *shared_stereo : *own_stereo),
        rgbd_renderer(shared_rgbd ? *shared_rgbd : *own_rgbd),
        stereo_noise(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kNoiseBank)),
                     6u * static_cast<std::size_t>(c.stereo.width) * c.stereo.height,
                     c.stereo.rgb_noise_std),
        rgbd_noise(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kNoiseBank), 1),
                   6u * static_cast<std::size_t>(c.rgbd.width) * c.rgbd.height,
                   c.rgbd.rgb_noise_std) {
    if (stereo_renderer.width() != c.stereo.width || stereo_renderer.height() != c.stereo.height ||
        rgbd_renderer.width() != c.rgbd.width || rgbd_renderer.height() != c.rgbd.height) {
      throw std::logic_error("LitchiRig: a shared renderer's size is not its camera's");
    }
    if (shared_stereo) stereo_renderer.ClearAssets();
    if (shared_rgbd) rgbd_renderer.ClearAssets();
    lighting = ToRenderLighting(c.lighting);
    render::Asset fruit = Load(c, "fruit.gltf"), stem = Load(c, "stem.gltf"),
                  leaf = Load(c, "leaf.gltf"), box = Load(c, "box.gltf");
    render::ApplyTextureVariant(c.fruit_texture_variant, &fruit);
    render::ApplyTextureVariant(c.background_texture_variant, &box);
    render::Renderer* rs[2] = {&stereo_renderer, &rgbd_renderer};
    for (int i = 0; i < 2; ++i) {
      fruit_asset[i] = rs[i]->AddAsset(fruit);
      stem_asset[i] = rs[i]->AddAsset(stem);
      leaf_asset[i] = rs[i]->AddAsset(leaf);
      box_asset[i] = rs[i]->AddAsset(box);
    }
    fruit_tris = fruit.TriangleCount();
    stem_tris = stem.TriangleCount();
    leaf_tris = leaf.TriangleCount();
    box_tris = box.TriangleCount();
    const StereoRigConfig& s = c.stereo;
    left.intrinsics = {s.width, s.height, s.fx, s.fy, 0.5 * (s.width - 1), 0.5 * (s.height - 1),
                       {}};
    left.X_WC = LookingAlongY(s.position);
    right = left;
    right.X_WC = LookingAlongY(s.position + Eigen::Vector3d(s.baseline, 0, 0));
    rgbd.intrinsics = IntrinsicsFromHfov(c.rgbd.width, c.rgbd.height, c.rgbd.hfov_deg);
    rgbd.X_WC = LookingAlongY(c.rgbd.position);
    right_as_built = right;
    if (s.error_rotation_deg > 0.0 || s.error_translation > 0.0) {
      std::mt19937_64 rng(StreamSeed(seed, kStereoErrorStream));
      std::normal_distribution<double> n01(0.0, 1.0);
      Eigen::Vector3d axis(n01(rng), n01(rng), n01(rng));
      Eigen::Vector3d shift(n01(rng), n01(rng), n01(rng));
      const Eigen::AngleAxisd err(s.error_rotation_deg * kPi / 180.0, axis.normalized());
      right_as_built.X_WC.linear() = right.X_WC.linear() * err.toRotationMatrix();
      right_as_built.X_WC.translation() += shift.normalized() * s.error_translation;
    }
  }

  // A flat checkerboard: (inner_cols + 1) x (inner_rows + 1) squares inside a one-square white
  // margin, in the x-y plane of its frame (one unit a square), facing +z, its first inner corner
  // at (2, 2).
  static render::Asset CheckerboardAsset(const CalibrationTargetConfig& b) {
    const int w = b.inner_cols + 3, h = b.inner_rows + 3;  // squares, margin included
    constexpr int kPx = 16;                                // texture pixels per square
    render::Asset a;
    render::TextureImage t;
    t.width = w * kPx;
    t.height = h * kPx;
    t.rgba.assign(static_cast<std::size_t>(t.width) * t.height * 4, 255);
    for (int y = 0; y < t.height; ++y) {
      for (int x = 0; x < t.width; ++x) {
        const int sx = x / kPx, sy = y / kPx;
        const bool inside = sx >= 1 && sx < w - 1 && sy >= 1 && sy < h - 1;
        const std::uint8_t v = inside && (sx + sy) % 2 == 0 ? 20 : 235;
        std::uint8_t* p = &t.rgba[(static_cast<std::size_t>(y) * t.width + x) * 4];
        p[0] = p[1] = p[2] = v;
      }
    }
    a.textures.push_back(std::move(t));
    render::MeshPrimitive q;
    // Texture row 0 is the top: v runs down the board's -y... keep u along +x, v along +y.
    q.positions = {0, 0, 0, float(w), 0, 0, float(w), float(h), 0, 0, float(h), 0};
    q.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    q.uvs = {0, 0, 1, 0, 1, 1, 0, 1};
    q.indices = {0, 1, 2, 0, 2, 3};
    q.texture = 0;
    a.primitives.push_back(std::move(q));
    return a;
  }

  render::DrawItem Item(int asset, const Eigen::Matrix4d& X, const Eigen::Vector3d& color,
                        std::uint16_t id, std::size_t tris, bool shadow) {
    render::DrawItem it;
    it.asset = asset;
    it.X_WA = X;
    it.color = color.cast<float>();
    it.instance_id = id;
    it.casts_shadow = shadow;
    last_triangles += tris;
    return it;
  }

  static Eigen::Matrix4d LeafMatrix(const LeafSpec& l) {
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d side = l.normal_W.cross(l.direction_W).normalized();
    X.block<3, 1>(0, 0) = l.direction_W * l.length;
    X.block<3, 1>(0, 1) = side * l.width;
    X.block<3, 1>(0, 2) = l.normal_W;
    X.block<3, 1>(0, 3) = l.base_W;
    return X;
  }

  static std::uint16_t LeafId(std::size_t i) {
    return static_cast<std::uint16_t>(kLeafInstanceId + std::min<std::size_t>(i, 999));
  }

  // One cluster's fruits (ids from first_fruit_id), pedicels, stems (stem_id), branch, leaves.
  void ClusterItems(const PosedCluster& pc, int r, int first_fruit_id, std::uint16_t stem_id,
                    bool shadow, std::size_t* leaves, std::vector<render::DrawItem>* items) {
    const ClusterSpec& spec = *pc.spec;
    const ClusterSnapshot& pose = *pc.pose;
    const Eigen::Vector3d stem_color = spec.stem_color;
    for (std::size_t i = 0; i < pose.fruits.size(); ++i) {
      const FruitSpec& f = spec.fruits[i];
      Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
      X.block<3, 3>(0, 0) = pose.fruits[i].linear() * (f.diameter * f.axes).asDiagonal();
      X.block<3, 1>(0, 3) = pose.fruits[i].translation();
      items->push_back(Item(fruit_asset[r], X, f.color,
                            static_cast<std::uint16_t>(first_fruit_id + static_cast<int>(i)),
                            fruit_tris, shadow));
      items->push_back(Item(stem_asset[r],
                            CylinderBetween(pose.pedicel_tops[i], pose.fruits[i].translation(),
                                            spec.pedicel_diameter),
                            stem_color, stem_id, stem_tris, shadow));
    }
    for (std::size_t i = 0; i < pose.segments.size(); ++i) {
      // Overlap the joints a little so that the stem reads as one piece.
      const Eigen::Vector3d a = pose.segments[i].first, b = pose.segments[i].second;
      const Eigen::Vector3d ext = (b - a).normalized() * 0.5 * spec.segments[i].diameter;
      items->push_back(Item(stem_asset[r],
                            CylinderBetween(a - ext, b + ext, spec.segments[i].diameter),
                            stem_color, stem_id, stem_tris, shadow));
    }
    items->push_back(
        Item(stem_asset[r],
             CylinderBetween(spec.anchor_W - 0.25 * spec.branch_direction_W,
                             spec.anchor_W + 0.25 * spec.branch_direction_W, spec.branch_diameter),
             spec.branch_color, kBranchInstanceId, stem_tris, shadow));
    for (const LeafSpec& l : spec.leaves) {
      items->push_back(
          Item(leaf_asset[r], LeafMatrix(l), l.color, LeafId((*leaves)++), leaf_tris, shadow));
    }
  }

  // The orchard around the clusters: the tree's wood and leaves (casting the sun's shadow on the
  // ground), the row behind, the ground and the sky.
  void OrchardItems(const OrchardSpec& o, int r, bool shadow, std::size_t* leaves,
                    std::vector<render::DrawItem>* items) {
    for (const WoodSpec& w : o.wood) {
      items->push_back(Item(stem_asset[r], CylinderBetween(w.p0_W, w.p1_W, w.diameter),
                            o.wood_color, kBranchInstanceId, stem_tris, shadow));
    }
    for (const LeafSpec& l : o.leaflets) {
      items->push_back(
          Item(leaf_asset[r], LeafMatrix(l), l.color, LeafId((*leaves)++), leaf_tris, shadow));
    }
    for (const BackgroundTree& t : o.background) {
      items->push_back(Item(stem_asset[r],
                            CylinderBetween(t.trunk.p0_W, t.trunk.p1_W, t.trunk.diameter),
                            o.wood_color, kSceneryInstanceId, stem_tris, false));
      for (const auto& [centre, radii] : t.blobs) {
        Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
        X.block<3, 3>(0, 0) = (2.0 * radii).asDiagonal();
        X.block<3, 1>(0, 3) = centre;
        items->push_back(Item(fruit_asset[r], X, t.color, kSceneryInstanceId, fruit_tris, false));
      }
    }
    Eigen::Matrix4d ground = Eigen::Matrix4d::Identity();
    ground.block<3, 3>(0, 0) = Eigen::Vector3d(80.0, 80.0, 0.1).asDiagonal();
    ground.block<3, 1>(0, 3) = Eigen::Vector3d(0.0, 30.0, -0.05);
    items->push_back(
        Item(box_asset[r], ground, o.ground_color, kSceneryInstanceId, box_tris, false));
    Eigen::Matrix4d sky = Eigen::Matrix4d::Identity();
    sky.block<3, 3>(0, 0) = Eigen::Vector3d(160.0, 0.1, 60.0).asDiagonal();
    sky.block<3, 1>(0, 3) = Eigen::Vector3d(0.0, 45.0, 10.0);
    render::DrawItem s = Item(box_asset[r], sky, o.sky_color, 0, box_tris, false);
    items->push_back(s);
  }

  // Everything of the scene for renderer r (0 stereo, 1 RGB-D), and the lighting it is lit by.
  std::vector<render::DrawItem> Items(const LitchiScene& scene, int r, render::Lighting* light) {
    if (scene.clusters.empty() || scene.clusters.size() > kMaxSceneClusters) {
      throw std::invalid_argument("LitchiRig: a scene has 1 to 64 clusters");
    }
    std::vector<render::DrawItem> items;
    last_triangles = 0;
    *light = lighting;
    const bool shadow = scene.orchard != nullptr && config.lighting.shadows;
    if (shadow) {
      // The ground (z = 0) receives the sun's shadow of the tree and its clusters.
      light->shadow_receivers.push_back(
          {Eigen::Vector4d(0, 0, 1, 0),
           {Eigen::Vector4d(1, 0, 0, 40), Eigen::Vector4d(-1, 0, 0, 40),
            Eigen::Vector4d(0, 1, 0, 10), Eigen::Vector4d(0, -1, 0, 70)}});
    }
    int next_fruit = 1;
    std::size_t leaves = 0;
    for (std::size_t c = 0; c < scene.clusters.size(); ++c) {
      ClusterItems(scene.clusters[c], r, next_fruit,
                   static_cast<std::uint16_t>(kStemInstanceId + c), shadow, &leaves, &items);
      next_fruit += static_cast<int>(scene.clusters[c].pose->fruits.size());
    }
    if (next_fruit - 1 > kMaxSceneFruits) {
      throw std::invalid_argument("LitchiRig: a scene has at most 999 fruits");
    }
    for (std::size_t i = 0; i < config.props.size(); ++i) {
      const PropConfig& pc = config.props[i];
      const bool leaf = pc.shape == PropShape::kLeaf;
      items.push_back(Item(leaf ? leaf_asset[r] : box_asset[r], PropMatrix(pc), pc.color,
                           static_cast<std::uint16_t>(kPropInstanceId + static_cast<int>(i)),
                           leaf ? leaf_tris : box_tris, false));
    }
    if (scene.orchard) {
      OrchardItems(*scene.orchard, r, shadow, &leaves, &items);
      return items;
    }
    // The lab's backdrop, 1 m behind the (first) cluster (not drawn as a cached static layer: the
    // rig never renders the same view twice in a row, so the cache would only cost a copy).
    const Eigen::Vector3d& anchor = scene.clusters.front().spec->anchor_W;
    Eigen::Matrix4d back = Eigen::Matrix4d::Identity();
    back.block<3, 3>(0, 0) = Eigen::Vector3d(6.0, 0.05, 4.0).asDiagonal();
    back.block<3, 1>(0, 3) = Eigen::Vector3d(anchor.x(), anchor.y() + 1.0, anchor.z() - 0.5);
    items.push_back(Item(box_asset[r], back, config.background_color, 0, box_tris, false));
    if (config.background_texture_variant != 0)
      items.back().uv_scale = Eigen::Vector2f(12.0f, 8.0f);
    return items;
  }

  // Every cluster's truth in a view (without the images).
  std::vector<ClusterViewTruth> Truths(const CameraModel& cam, const LitchiScene& scene,
                                       const IdImage& ids) const {
    std::vector<ClusterViewTruth> out;
    int first = 1;
    for (const PosedCluster& pc : scene.clusters) {
      out.push_back(Truth(cam, *pc.spec, *pc.pose, *pc.truth, first, ids));
      first += static_cast<int>(pc.pose->fruits.size());
    }
    return out;
  }

  // The first cluster's truth with the view's images.
  static ClusterViewTruth WithImages(const ClusterViewTruth& t, IdImage ids, DepthImage depth) {
    ClusterViewTruth out = t;
    out.ids = std::move(ids);
    out.depth = std::move(depth);
    return out;
  }

  ClusterViewTruth Truth(const CameraModel& cam, const ClusterSpec& spec,
                         const ClusterSnapshot& pose, const ClusterTruth& truth, int first_fruit_id,
                         const IdImage& ids) const {
    ClusterViewTruth v;
    v.first_fruit_id = first_fruit_id;
    const int n = static_cast<int>(pose.fruits.size());
    const CameraIntrinsics& k = cam.intrinsics;
    const Eigen::Isometry3d X_CW = cam.X_WC.inverse();
    int x0 = k.width, y0 = k.height, x1 = -1, y1 = -1;
    std::vector<int> count(pose.fruits.size(), 0);
    for (int y = 0; y < k.height; ++y) {
      for (int x = 0; x < k.width; ++x) {
        const int i = static_cast<int>(ids.at(x, y)) - first_fruit_id;
        if (i < 0 || i >= n) continue;
        ++count[static_cast<std::size_t>(i)];
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
    v.cluster_visible = x1 >= 0;
    if (v.cluster_visible) {
      v.box_px[0] = x0;
      v.box_px[1] = y0;
      v.box_px[2] = x1 + 1;
      v.box_px[3] = y1 + 1;
    }
    const Eigen::Vector3d pc = X_CW * truth.picking_point_W;
    v.picking_depth = pc.z();
    if (pc.z() > 0.0) {
      v.picking_px = Eigen::Vector2d(k.fx * pc.x() / pc.z() + k.cx, k.fy * pc.y() / pc.z() + k.cy);
      v.picking_in_image = v.picking_px.x() >= 0 && v.picking_px.y() >= 0 &&
                           v.picking_px.x() < k.width && v.picking_px.y() < k.height;
    }
    for (std::size_t i = 0; i < pose.fruits.size(); ++i) {
      FruitView f;
      f.fruit = static_cast<int>(i);
      const Eigen::Vector3d c = X_CW * pose.fruits[i].translation();
      f.centre_px = Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
      const double r_px = k.fx * 0.5 * spec.fruits[i].diameter / c.z();
      f.visible_pixels = count[i];
      f.projected_area_px = kPi * r_px * r_px;
      f.visible_fraction = std::min(1.0, count[i] / f.projected_area_px);
      v.fruits.push_back(f);
    }
    return v;
  }
};

LitchiRig::LitchiRig(const LitchiRigConfig& config, std::uint64_t seed, render::Renderer* stereo,
                     render::Renderer* rgbd)
    : impl_(std::make_unique<Impl>(RequireValid(config, "LitchiRigConfig"), seed, stereo, rgbd)) {}
LitchiRig::~LitchiRig() = default;

namespace {

LitchiScene OneCluster(const ClusterSpec& spec, const ClusterSnapshot& pose,
                       const ClusterTruth& truth) {
  LitchiScene scene;
  scene.clusters.push_back({&spec, &pose, &truth});
  return scene;
}

}  // namespace

StereoFrame LitchiRig::RenderStereo(const ClusterSpec& spec, const ClusterSnapshot& pose,
                                    const ClusterTruth& truth, std::uint64_t view_seed) {
  return RenderStereo(OneCluster(spec, pose, truth), view_seed);
}

RgbdFrame LitchiRig::RenderRgbd(const ClusterSpec& spec, const ClusterSnapshot& pose,
                                const ClusterTruth& truth, std::uint64_t view_seed) {
  return RenderRgbd(OneCluster(spec, pose, truth), view_seed);
}

StereoFrame LitchiRig::RenderStereo(const LitchiScene& scene, std::uint64_t view_seed) {
  Impl& m = *impl_;
  const StereoRigConfig& s = m.config.stereo;
  StereoFrame f;
  f.left_camera = m.left;
  f.right_camera = m.right;
  f.baseline = s.baseline;
  render::Lighting light;
  const std::vector<render::DrawItem> items = m.Items(scene, 0, &light);
  render::RenderOutput out_l, out_r;
  m.stereo_renderer.Render(m.left, 0.05, 50.0, items, light, {}, &out_l);
  // The right camera as built: its mounting error moves the pose it renders from, not the
  // nominal rectified calibration.
  const CameraModel& right_true = m.right_as_built;
  m.stereo_renderer.Render(right_true, 0.05, 50.0, items, light, {}, &out_r);
  const std::size_t n = out_l.rgb.data.size();
  if (s.rgb_noise_std > 0.0) {
    render::ApplyRgbNoise(m.stereo_noise.RgbDn(StreamSeed(view_seed, 11), n), &out_l.rgb);
    render::ApplyRgbNoise(m.stereo_noise.RgbDn(StreamSeed(view_seed, 12), n), &out_r.rgb);
  }
  f.disparity = Image<float>(s.width, s.height, 1);
  for (std::size_t i = 0; i < out_l.depth.data.size(); ++i) {
    const float z = out_l.depth.data[i];
    f.disparity.data[i] = z > 0.0f ? static_cast<float>(s.fx * s.baseline / z) : 0.0f;
  }
  f.left = std::move(out_l.rgb);
  f.right = std::move(out_r.rgb);
  f.left_clusters = m.Truths(m.left, scene, out_l.ids);
  f.right_clusters = m.Truths(right_true, scene, out_r.ids);
  f.left_truth =
      Impl::WithImages(f.left_clusters.front(), std::move(out_l.ids), std::move(out_l.depth));
  f.right_truth =
      Impl::WithImages(f.right_clusters.front(), std::move(out_r.ids), std::move(out_r.depth));
  return f;
}

RgbdFrame LitchiRig::RenderRgbd(const LitchiScene& scene, std::uint64_t view_seed) {
  Impl& m = *impl_;
  RgbdFrame f;
  f.camera = m.rgbd;
  render::Lighting light;
  const std::vector<render::DrawItem> items = m.Items(scene, 1, &light);
  render::RenderOutput out;
  m.rgbd_renderer.Render(m.rgbd, 0.05, 50.0, items, light, {}, &out);
  DepthImage true_depth = out.depth;
  const std::size_t n = out.rgb.data.size();
  if (m.config.rgbd.rgb_noise_std > 0.0) {
    render::ApplyRgbNoise(m.rgbd_noise.RgbDn(StreamSeed(view_seed, 21), n), &out.rgb);
  }
  render::ApplyDepthNoise(m.config.rgbd.depth,
                          m.rgbd_noise.Gaussian(StreamSeed(view_seed, 22), out.depth.data.size()),
                          &out.depth);
  f.rgb = std::move(out.rgb);
  f.depth = std::move(out.depth);
  f.clusters = m.Truths(m.rgbd, scene, out.ids);
  f.truth = Impl::WithImages(f.clusters.front(), std::move(out.ids), std::move(true_depth));
  return f;
}

CameraModel LitchiRig::LeftCamera() const { return impl_->left; }
CameraModel LitchiRig::RightCamera() const { return impl_->right; }
CameraModel LitchiRig::RightCameraAsBuilt() const { return impl_->right_as_built; }

std::vector<std::pair<ImageRgb8, ImageRgb8>> LitchiRig::RenderCalibrationViews(std::uint64_t seed) {
  Impl& m = *impl_;
  const StereoRigConfig& s = m.config.stereo;
  const CalibrationTargetConfig& b = s.calibration;
  if (m.board_asset < 0) m.board_asset = m.stereo_renderer.AddAsset(Impl::CheckerboardAsset(b));
  std::mt19937_64 rng(StreamSeed(seed, 0x626f6172 /* "boar" */));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // The rig's mid-point and the extent of the common view at the board's distance.
  const Eigen::Vector3d mid = s.position + Eigen::Vector3d(0.5 * s.baseline, 0, 0);
  const double half_w = 0.5 * s.width / s.fx * b.distance_m - 0.5 * s.baseline;
  const double half_h = 0.5 * s.height / s.fy * b.distance_m;
  const double side_w = (b.inner_cols + 3) * b.square_m, side_h = (b.inner_rows + 3) * b.square_m;
  std::vector<std::pair<ImageRgb8, ImageRgb8>> views;
  for (int i = 0; i < b.poses; ++i) {
    // Board centre over a 3 x 3 pattern of the view (as far out as the board still fits), tilted
    // about its horizontal and vertical axes and turned a little in its plane.
    const double fx = std::max(0.0, half_w - 0.6 * side_w),
                 fz = std::max(0.0, half_h - 0.6 * side_h);
    const Eigen::Vector3d centre = mid + Eigen::Vector3d(fx * ((i % 3) - 1 + 0.3 * u(rng)),
                                                         b.distance_m * (1.0 + 0.1 * u(rng)),
                                                         fz * (((i / 3) % 3) - 1 + 0.3 * u(rng)));
    const double tilt = b.max_tilt_deg * kPi / 180.0;
    // Board frame -> world (a rotation): x to +x, y to +z, z (its face) towards the rig (-y).
    const Eigen::Matrix3d facing = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt * u(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(tilt * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix() *
                              facing;
    render::DrawItem board;
    board.asset = m.board_asset;
    board.X_WA = Eigen::Matrix4d::Identity();
    board.X_WA.block<3, 3>(0, 0) = R * b.square_m;
    board.X_WA.block<3, 1>(0, 3) = centre - R * Eigen::Vector3d(0.5 * side_w, 0.5 * side_h, 0.0);
    render::RenderOutput l, r;
    const render::RenderRequest rgb_only{true, false, false, {}};
    m.stereo_renderer.Render(m.left, 0.05, 50.0, {board}, m.lighting, rgb_only, &l);
    m.stereo_renderer.Render(m.right_as_built, 0.05, 50.0, {board}, m.lighting, rgb_only, &r);
    if (s.rgb_noise_std > 0.0) {
      const std::size_t n = l.rgb.data.size();
      render::ApplyRgbNoise(m.stereo_noise.RgbDn(StreamSeed(seed, 31, i), n), &l.rgb);
      render::ApplyRgbNoise(m.stereo_noise.RgbDn(StreamSeed(seed, 32, i), n), &r.rgb);
    }
    views.emplace_back(std::move(l.rgb), std::move(r.rgb));
  }
  return views;
}
CameraModel LitchiRig::RgbdCamera() const { return impl_->rgbd; }
void LitchiRig::SetRgbdPosition(const Eigen::Vector3d& position_W) {
  impl_->rgbd.X_WC = LookingAlongY(position_W);
}
std::size_t LitchiRig::LastTriangleCount() const { return impl_->last_triangles; }
std::string LitchiRig::RendererDescription() const { return impl_->stereo_renderer.Description(); }

}  // namespace silbench::sim
