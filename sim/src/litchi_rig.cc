#include "silbench/sim/litchi_rig.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <stdexcept>

#include "calibration_board.h"
#include "litchi_camera.h"
#include "litchi_look.h"
#include "litchi_view_truth.h"
#include "plant_assets.h"
#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"
#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/procedural_texture.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/render/sensor_noise.h"
#include "silbench/sim/render/stereo_depth.h"
#include "stage_lighting.h"

namespace silbench::sim {
namespace {

constexpr std::uint64_t kBoardStream = 0x6d616465;  // "made"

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

std::unique_ptr<render::Renderer> MakeRenderer(const RenderSize& size, const LitchiRigConfig& c) {
  return std::make_unique<render::Renderer>(size.width, size.height, c.gl_backend);
}

bool Physical(const render::ColourCameraConfig& c) {
  return c.imaging == render::Imaging::kPhysical;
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
  int twig_asset[2] = {0, 0}, leaflet_asset[2] = {0, 0};  // a grown tree's (plant_assets.h)
  RealLook real[2];               // look: real (litchi_look.h), each renderer's
  CameraModel left, right, rgbd;  // the nominal rectified pair; the RGB-D camera as it reports
  LitchiCamera left_cam, right_cam, rgbd_cam;  // each as built (litchi_camera.h)
  int board_asset = -1;  // the calibration checkerboard (stereo renderer), made on demand
  std::uint64_t rig_seed = 0;
  Eigen::Vector3d rgbd_velocity = Eigen::Vector3d::Zero();  // m/s, the RGB-D camera's
  // A video (SetRgbdVideo): the auto exposure's setting for the next frame, once metered.
  bool rgbd_video = false;
  bool rgbd_sensor_depth = true;  // SetRgbdSensorDepth
  std::optional<render::ExposureSetting> rgbd_exposure;
  // The noise banks (millions of draws each), made when a camera first takes a view.
  render::LazyNoiseBank stereo_noise, rgbd_noise;
  std::size_t last_triangles = 0;
  std::size_t fruit_tris = 0, stem_tris = 0, leaf_tris = 0, box_tris = 0;
  std::size_t twig_tris = 0, leaflet_tris = 0;

  static render::Asset Load(const LitchiRigConfig& c, const char* name) {
    return render::LoadGltfAsset((std::filesystem::path(c.assets_dir) / name).string());
  }

  Impl(const LitchiRigConfig& c, std::uint64_t seed, render::Renderer* shared_stereo,
       render::Renderer* shared_rgbd)
      : config(c),
        own_stereo(shared_stereo ? nullptr : MakeRenderer(LitchiStereoRenderSize(c), c)),
        own_rgbd(shared_rgbd ? nullptr : MakeRenderer(LitchiRgbdRenderSize(c), c)),
        stereo_renderer(shared_stereo ? *shared_stereo : *own_stereo),
        rgbd_renderer(shared_rgbd ? *shared_rgbd : *own_rgbd),
        stereo_noise(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kNoiseBank)),
                     6u * static_cast<std::size_t>(c.stereo.width) * c.stereo.height,
                     c.stereo.camera.rgb_noise_std, Physical(c.stereo.camera)),
        rgbd_noise(StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kNoiseBank), 1),
                   6u * static_cast<std::size_t>(c.rgbd.width) * c.rgbd.height,
                   c.rgbd.camera.rgb_noise_std, Physical(c.rgbd.camera)) {
    const RenderSize ss = LitchiStereoRenderSize(c), rgbd_size = LitchiRgbdRenderSize(c);
    if (stereo_renderer.width() != ss.width || stereo_renderer.height() != ss.height ||
        rgbd_renderer.width() != rgbd_size.width || rgbd_renderer.height() != rgbd_size.height) {
      throw std::logic_error("LitchiRig: a shared renderer's size is not its camera's render size");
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
    const render::Asset twig = TwigAsset(stem), leaflet = LeafletAsset(leaf);
    for (int i = 0; i < 2; ++i) {
      twig_asset[i] = rs[i]->AddAsset(twig);
      leaflet_asset[i] = rs[i]->AddAsset(leaflet);
    }
    if (c.look == LitchiLook::kReal) {
      const std::shared_ptr<const RealLookAssets> made = SharedRealLookAssets(c, box);
      for (int i = 0; i < 2; ++i) real[i] = RealLook(*rs[i], *made, fruit);
    }
    twig_tris = twig.TriangleCount();
    leaflet_tris = leaflet.TriangleCount();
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
    rig_seed = seed;
    BuildLitchiCameras(c, seed, ss, rgbd_size, left, right, &rgbd, &left_cam, &right_cam,
                       &rgbd_cam);
  }

  render::DrawItem Item(int asset, const Eigen::Matrix4d& X, const Eigen::Vector3d& color,
                        std::uint16_t id, std::size_t tris, bool shadow) {
    last_triangles += tris;
    return MakeItem(asset, X, color, id, shadow);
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
                    bool shadow, bool draw_branch, std::size_t* leaves,
                    std::vector<render::DrawItem>* items) {
    const ClusterSpec& spec = *pc.spec;
    const ClusterSnapshot& pose = *pc.pose;
    const Eigen::Vector3d stem_color = spec.stem_color;
    const bool real_look = config.look == LitchiLook::kReal;
    for (std::size_t i = 0; i < pose.fruits.size(); ++i) {
      const FruitSpec& f = spec.fruits[i];
      const auto id = static_cast<std::uint16_t>(first_fruit_id + static_cast<int>(i));
      if (real_look) {
        real[r].AddFruit(f, pose.fruits[i], pose.pedicel_tops[i], id, shadow,
                         {items, &last_triangles});
      } else {
        Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
        X.block<3, 3>(0, 0) = pose.fruits[i].linear() * (f.diameter * f.axes).asDiagonal();
        X.block<3, 1>(0, 3) = pose.fruits[i].translation();
        items->push_back(Item(fruit_asset[r], X, f.color, id, fruit_tris, shadow));
      }
      items->push_back(Item(stem_asset[r],
                            CylinderBetween(pose.pedicel_tops[i], pose.fruits[i].translation(),
                                            spec.pedicel_diameter),
                            stem_color, stem_id, stem_tris, shadow));
    }
    for (std::size_t i = 0; i < pose.segments.size(); ++i) {
      // Overlap the joints a little so that the stem reads as one piece.
      // The real look's rachis (the main stem) is wood: the branch's colour, tapering.
      const bool rachis = real_look && static_cast<int>(i) < spec.main_segments;
      const double d =
          spec.segments[i].diameter *
          (rachis ? RealLook::RachisScale(static_cast<int>(i), spec.main_segments) : 1.0);
      const Eigen::Vector3d a = pose.segments[i].first, b = pose.segments[i].second;
      const Eigen::Vector3d ext = (b - a).normalized() * 0.5 * d;
      items->push_back(Item(stem_asset[r], CylinderBetween(a - ext, b + ext, d),
                            rachis ? spec.branch_color : stem_color, stem_id, stem_tris, shadow));
    }
    if (draw_branch) {
      items->push_back(Item(
          stem_asset[r],
          CylinderBetween(spec.anchor_W - 0.25 * spec.branch_direction_W,
                          spec.anchor_W + 0.25 * spec.branch_direction_W, spec.branch_diameter),
          spec.branch_color, kBranchInstanceId, stem_tris, shadow));
    }
    for (const LeafSpec& l : spec.leaves) {
      items->push_back(
          Item(leaf_asset[r], LeafMatrix(l), l.color, LeafId((*leaves)++), leaf_tris, shadow));
    }
  }

  // The orchard around the clusters: the tree's wood and leaves (casting the sun's shadow on the
  // ground), the row behind, the ground and the sky.
  void OrchardItems(const OrchardSpec& o, int r, bool shadow, const render::Lighting& light,
                    std::size_t* leaves, std::vector<render::DrawItem>* items) {
    for (const WoodSpec& w : o.wood) {
      // A grown tree's pieces overlap at their joints by half a diameter, so bends stay closed.
      const Eigen::Vector3d ext =
          o.shoots ? Eigen::Vector3d((w.p1_W - w.p0_W).normalized() * 0.5 * w.diameter)
                   : Eigen::Vector3d::Zero();
      // A grown tree's thin pieces (twigs, shoots, rachises) and its leaflets are low-poly.
      const bool thin = o.shoots && w.diameter < 0.02;
      items->push_back(Item(thin ? twig_asset[r] : stem_asset[r],
                            CylinderBetween(w.p0_W - ext, w.p1_W + ext, w.diameter), o.wood_color,
                            kBranchInstanceId, thin ? twig_tris : stem_tris, shadow));
    }
    for (const LeafSpec& l : o.leaflets) {
      items->push_back(Item(o.shoots ? leaflet_asset[r] : leaf_asset[r], LeafMatrix(l), l.color,
                            LeafId((*leaves)++), o.shoots ? leaflet_tris : leaf_tris, shadow));
    }
    for (const BackgroundTree& t : o.background) {
      for (const WoodSpec& w : t.wood) {
        items->push_back(Item(twig_asset[r], CylinderBetween(w.p0_W, w.p1_W, w.diameter),
                              o.wood_color, kSceneryInstanceId, twig_tris, false));
      }
      for (const LeafSpec& l : t.leaflets) {
        items->push_back(Item(leaflet_asset[r], LeafMatrix(l), t.color, kSceneryInstanceId,
                              leaflet_tris, false));
      }
      if (!t.wood.empty()) continue;  // grown: no trunk pole and blobs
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
    if (config.look == LitchiLook::kReal) {
      const Eigen::Vector3d eye = (r == 0 ? left : rgbd).X_WC.translation();
      real[r].AddGroundAndSky(o.ground_color, o.sky_color, eye, light, {items, &last_triangles});
      return;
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
      // A grown tree's shoot holds the cluster; otherwise its own piece of branch is drawn.
      const bool branch = scene.orchard == nullptr || !scene.orchard->shoots;
      ClusterItems(scene.clusters[c], r, next_fruit,
                   static_cast<std::uint16_t>(kStemInstanceId + c), shadow, branch, &leaves,
                   &items);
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
      OrchardItems(*scene.orchard, r, shadow, *light, &leaves, &items);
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

  // The lab's backdrop `distance` in front of the stereo rig (behind the calibration board).
  render::DrawItem Backdrop(double distance) {
    const Eigen::Vector3d& p = config.stereo.position;
    Eigen::Matrix4d back = Eigen::Matrix4d::Identity();
    back.block<3, 3>(0, 0) = Eigen::Vector3d(6.0, 0.05, 4.0).asDiagonal();
    back.block<3, 1>(0, 3) =
        Eigen::Vector3d(p.x() + 0.5 * config.stereo.baseline, p.y() + distance, p.z());
    render::DrawItem it = Item(box_asset[0], back, config.background_color, 0, box_tris, false);
    if (config.background_texture_variant != 0) it.uv_scale = Eigen::Vector2f(12.0f, 8.0f);
    return it;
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

StereoFrame LitchiRig::RenderStereo(const LitchiScene& scene, std::uint64_t view_seed, bool right) {
  Impl& m = *impl_;
  const StereoRigConfig& s = m.config.stereo;
  StereoFrame f;
  f.left_camera = m.left;
  f.right_camera = m.right;
  f.baseline = s.baseline;
  render::Lighting light;
  const std::vector<render::DrawItem> items = m.Items(scene, 0, &light);
  render::RenderOutput out_l, out_r;
  // The cameras as built: the right one's mounting error (and with physical imaging each one's
  // tolerances and lens) move what they see, not the nominal rectified calibration.
  if (m.left_cam.physical()) {
    // One exposure for both (the pair is triggered and set together), metered on the left.
    const StillShot shot{&items, &light, m.config.lighting.illuminance_lux, {}, 0.05, 50.0};
    render::ExposureSetting setting;
    out_l = ShootStill(m.left_cam, m.stereo_renderer, shot, *m.stereo_noise,
                       StreamSeed(view_seed, 11), false, &setting);
    if (right) {
      out_r = ShootStill(m.right_cam, m.stereo_renderer, shot, *m.stereo_noise,
                         StreamSeed(view_seed, 12), true, &setting);
    }
    f.exposure_s = setting.exposure_s;
    f.gain = setting.gain;
  } else {
    m.stereo_renderer.Render(m.left, 0.05, 50.0, items, light, {}, &out_l);
    if (right) m.stereo_renderer.Render(m.right_cam.as_built, 0.05, 50.0, items, light, {}, &out_r);
    const std::size_t n = out_l.rgb.data.size();
    if (s.camera.rgb_noise_std > 0.0) {
      render::ApplyRgbNoise(m.stereo_noise->RgbDn(StreamSeed(view_seed, 11), n), &out_l.rgb);
      if (right)
        render::ApplyRgbNoise(m.stereo_noise->RgbDn(StreamSeed(view_seed, 12), n), &out_r.rgb);
    }
  }
  f.disparity = Image<float>(s.width, s.height, 1);
  for (std::size_t i = 0; i < out_l.depth.data.size(); ++i) {
    const float z = out_l.depth.data[i];
    f.disparity.data[i] = z > 0.0f ? static_cast<float>(s.fx * s.baseline / z) : 0.0f;
  }
  f.left = std::move(out_l.rgb);
  f.right = std::move(out_r.rgb);
  f.left_clusters = ViewTruths(m.left_cam.as_built, scene, out_l.ids);
  f.left_truth =
      WithViewImages(f.left_clusters.front(), std::move(out_l.ids), std::move(out_l.depth));
  if (!right) return f;
  f.right_clusters = ViewTruths(m.right_cam.as_built, scene, out_r.ids);
  f.right_truth =
      WithViewImages(f.right_clusters.front(), std::move(out_r.ids), std::move(out_r.depth));
  return f;
}

RgbdFrame LitchiRig::RenderRgbd(const LitchiScene& scene, std::uint64_t view_seed) {
  Impl& m = *impl_;
  const LitchiRgbdConfig& rc = m.config.rgbd;
  RgbdFrame f;
  f.camera = m.rgbd;
  render::Lighting light;
  const std::vector<render::DrawItem> items = m.Items(scene, 1, &light);
  render::RenderOutput out;
  ImageRgb8 clean;  // the colour before its noise: where the depth camera finds no texture
  const bool matching =
      m.rgbd_sensor_depth && rc.depth.model == render::DepthNoiseConfig::Model::kStereoMatching;
  if (m.rgbd_cam.physical()) {
    const StillShot shot{&items, &light,         m.config.lighting.illuminance_lux, {}, 0.05,
                         50.0,   m.rgbd_velocity};
    // A still view meters itself; a video's frame takes the setting the last frame left.
    const bool metered = m.rgbd_video && m.rgbd_exposure.has_value();
    render::ExposureSetting setting = metered ? *m.rgbd_exposure : render::ExposureSetting{};
    out = ShootStill(m.rgbd_cam, m.rgbd_renderer, shot, *m.rgbd_noise, StreamSeed(view_seed, 21),
                     metered, &setting, matching || m.rgbd_video ? &clean : nullptr);
    f.exposure_s = setting.exposure_s;
    f.gain = setting.gain;
    if (m.rgbd_video) {
      const render::ColourCameraConfig& cc = rc.camera;
      m.rgbd_exposure = render::NextExposure(cc.imager, cc.auto_exposure, cc.exposure_mode,
                                             m.config.lighting.illuminance_lux, setting,
                                             render::MeanLevel(clean));
    }
  } else {
    m.rgbd_renderer.Render(m.rgbd, 0.05, 50.0, items, light, {}, &out);
    if (matching) clean = out.rgb;
    if (rc.camera.rgb_noise_std > 0.0) {
      render::ApplyRgbNoise(m.rgbd_noise->RgbDn(StreamSeed(view_seed, 21), out.rgb.data.size()),
                            &out.rgb);
    }
  }
  DepthImage true_depth = m.rgbd_sensor_depth ? out.depth : std::move(out.depth);
  if (m.rgbd_sensor_depth) {
    const float* gaussian =
        m.rgbd_noise->Gaussian(StreamSeed(view_seed, 22), out.depth.data.size());
    if (matching) {
      render::ApplyStereoDepth(rc.depth, gaussian, StreamSeed(view_seed, 23),
                               m.rgbd_cam.as_built.intrinsics.fx, clean, &out.depth);
    } else {
      render::ApplyDepthNoise(rc.depth, gaussian, &out.depth);
    }
    f.depth = std::move(out.depth);
  }
  f.rgb = std::move(out.rgb);
  f.clusters = ViewTruths(m.rgbd_cam.as_built, scene, out.ids);
  f.truth = WithViewImages(f.clusters.front(), std::move(out.ids), std::move(true_depth));
  return f;
}

CameraModel LitchiRig::LeftCamera() const { return impl_->left; }
CameraModel LitchiRig::RightCamera() const { return impl_->right; }
CameraModel LitchiRig::LeftCameraAsBuilt() const { return impl_->left_cam.as_built; }
CameraModel LitchiRig::RightCameraAsBuilt() const { return impl_->right_cam.as_built; }

std::vector<std::pair<ImageRgb8, ImageRgb8>> LitchiRig::RenderCalibrationViews(std::uint64_t seed) {
  Impl& m = *impl_;
  const StereoRigConfig& s = m.config.stereo;
  const CalibrationTargetConfig& b = s.calibration;
  if (m.board_asset < 0) {
    // The lab's board as printed and mounted (physical imaging: not quite flat, not quite to
    // scale; an ideal board otherwise).
    const BoardImperfection made =
        m.left_cam.physical() ? DrawBoardImperfection(b, StreamSeed(m.rig_seed, kBoardStream))
                              : BoardImperfection{};
    m.board_asset = m.stereo_renderer.AddAsset(CheckerboardAsset(b, made));
  }
  std::vector<std::pair<ImageRgb8, ImageRgb8>> views;
  const std::vector<Eigen::Matrix4d> poses = BoardPoses(s, seed);
  render::ExposureSetting setting;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    render::DrawItem board;
    board.asset = m.board_asset;
    board.X_WA = poses[i];
    render::RenderOutput l, r;
    const render::RenderRequest rgb_only{true, false, false, {}};
    const std::uint64_t k = i;
    if (m.left_cam.physical()) {
      // The board held in the lab, the backdrop behind it; the exposure set on the first view
      // and kept (a lab fixes it before the series).
      const std::vector<render::DrawItem> items = {board, m.Backdrop(b.distance_m + 1.0)};
      const StillShot shot{&items,   &m.lighting, m.config.lighting.illuminance_lux,
                           rgb_only, 0.05,        50.0};
      l = ShootStill(m.left_cam, m.stereo_renderer, shot, *m.stereo_noise, StreamSeed(seed, 31, k),
                     i > 0, &setting);
      r = ShootStill(m.right_cam, m.stereo_renderer, shot, *m.stereo_noise, StreamSeed(seed, 32, k),
                     true, &setting);
    } else {
      m.stereo_renderer.Render(m.left, 0.05, 50.0, {board}, m.lighting, rgb_only, &l);
      m.stereo_renderer.Render(m.right_cam.as_built, 0.05, 50.0, {board}, m.lighting, rgb_only, &r);
      if (s.camera.rgb_noise_std > 0.0) {
        const std::size_t n = l.rgb.data.size();
        render::ApplyRgbNoise(m.stereo_noise->RgbDn(StreamSeed(seed, 31, k), n), &l.rgb);
        render::ApplyRgbNoise(m.stereo_noise->RgbDn(StreamSeed(seed, 32, k), n), &r.rgb);
      }
    }
    views.emplace_back(std::move(l.rgb), std::move(r.rgb));
  }
  return views;
}
CameraModel LitchiRig::RgbdCamera() const { return impl_->rgbd; }

RenderSize LitchiStereoRenderSize(const LitchiRigConfig& c) {
  const StereoRigConfig& s = c.stereo;
  const render::ColourCameraConfig& cam = s.camera;
  if (!Physical(cam) || !cam.lens_distortion) return {s.width, s.height};
  // The widest pinhole the tolerances can ask for: the most barrel k1 they allow, and room for
  // the centre's and the decentering's shifts.
  CameraIntrinsics k{s.width, s.height, s.fx, s.fy, 0.5 * (s.width - 1), 0.5 * (s.height - 1), {}};
  k.distortion = cam.distortion;
  k.distortion[0] -= 3.0 * s.tolerances.k1;
  const CameraIntrinsics p = render::PinholeRenderIntrinsics(k);
  const int margin = static_cast<int>(std::ceil(3.0 * s.tolerances.principal_point_px)) + 4;
  return {p.width + 2 * margin, p.height + 2 * margin};
}

RenderSize LitchiRgbdRenderSize(const LitchiRigConfig& c) {
  const LitchiRgbdConfig& r = c.rgbd;
  CameraIntrinsics k = IntrinsicsFromHfov(r.width, r.height, r.hfov_deg);
  k.distortion = r.camera.distortion;
  const CameraIntrinsics p = LitchiPinhole(r.camera, k);
  return {p.width, p.height};
}
void LitchiRig::SetRgbdPosition(const Eigen::Vector3d& position_W) {
  Impl& m = *impl_;
  m.rgbd.X_WC = LookingAlongY(position_W);
  m.rgbd_cam.nominal.X_WC = m.rgbd_cam.as_built.X_WC = m.rgbd_cam.pinhole.X_WC = m.rgbd.X_WC;
}
void LitchiRig::SetRgbdVideo(bool video) {
  impl_->rgbd_video = video;
  impl_->rgbd_exposure.reset();
}
void LitchiRig::SetRgbdSensorDepth(bool wanted) { impl_->rgbd_sensor_depth = wanted; }
void LitchiRig::SetRgbdVelocity(const Eigen::Vector3d& velocity_W) {
  impl_->rgbd_velocity = velocity_W;
}
std::size_t LitchiRig::LastTriangleCount() const { return impl_->last_triangles; }
std::string LitchiRig::RendererDescription() const { return impl_->stereo_renderer.Description(); }

}  // namespace silbench::sim
