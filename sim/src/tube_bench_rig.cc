#include "silbench/sim/tube_bench_rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>

#include "render/motion_blur.h"
#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/imager.h"
#include "silbench/sim/render/lens_warp.h"
#include "silbench/sim/render/procedural_texture.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/render/sensor_noise.h"
#include "stage_lighting.h"
#include "tube_bench_truth.h"

namespace silbench::sim {
namespace {

using render::DrawItem;

Eigen::Matrix4d Scaled(const Eigen::Isometry3d& X, const Eigen::Vector3d& scale) {
  Eigen::Matrix4d M = X.matrix();
  for (int c = 0; c < 3; ++c) M.col(c) *= scale[c];
  return M;
}

Eigen::Matrix4d BoxAt(const Eigen::Vector3d& center, const Eigen::Vector3d& size) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = center;
  return Scaled(X, size);
}

// The smallest band holding both (an empty band adds nothing).
render::RowBand Hull(const render::RowBand& a, const render::RowBand& b) {
  if (a.end <= a.begin) return b;
  if (b.end <= b.begin) return a;
  return {std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

// Where the tubes' shadows fall: the belt's top (within the belt), the wall's face and the
// floor, the floor only beyond the conveyor's own shadow (there the belt, not the tube, holds the
// sun off; the conveyor's shadow is not drawn). The scenery boxes are those of Items().
std::vector<render::ShadowReceiver> ShadowReceivers(const TubeBenchRigConfig& c) {
  using V = Eigen::Vector4d;
  const BeltConfig& b = c.world.belt;
  const double hl = 0.5 * b.length, hw = 0.5 * b.width;
  std::vector<render::ShadowReceiver> out;
  out.push_back(
      {V(0, 0, 1, -b.top_z), {V(1, 0, 0, hl), V(-1, 0, 0, hl), V(0, 1, 0, hw), V(0, -1, 0, hw)}});
  constexpr double kRoom = 15.0;  // the floor and wall boxes are 30 m wide
  if (c.scenery.wall) {
    out.push_back({V(0, -1, 0, c.scenery.wall_y),
                   {V(1, 0, 0, kRoom), V(-1, 0, 0, kRoom), V(0, 0, 1, 0), V(0, 0, -1, 4.0)}});
  }
  const Eigen::Vector3d l = c.lighting.sun_direction.normalized();
  if (c.scenery.floor && l.z() < -1e-6) {
    // A floor point (x, y, 0) sees the sun past the belt's far edge when the ray back to the sun
    // crosses the belt's height beyond it: s * (y + l_y * top_z / l_z) >= width / 2.
    const double side = l.y() >= 0.0 ? 1.0 : -1.0;
    out.push_back({V(0, 0, 1, 0),
                   {V(1, 0, 0, kRoom), V(-1, 0, 0, kRoom), V(0, 1, 0, kRoom), V(0, -1, 0, kRoom),
                    V(0, side, 0, side * l.y() * b.top_z / l.z() - hw)}});
  }
  return out;
}

}  // namespace

struct TubeBenchRig::Impl {
  const TubeBenchRigConfig config;
  const std::uint64_t seed;
  BenchWorld world;
  CameraModel camera;         // what the camera reports: the lens's intrinsics, distortion too
  CameraModel render_camera;  // the pinhole the renderer draws (padded under distortion)
  // Pinhole render -> lens image; null without distortion. Shared by rigs of the same camera.
  std::shared_ptr<const render::LensWarp> warp;
  render::RenderOutput pinhole_out;  // the render before the warp (kept between frames)
  render::RenderOutput lens_out;     // the lens image before the noise (kept likewise)
  // The rows where pinhole_out differs from the static scenery (none: no frame drawn yet).
  std::optional<render::RowBand> moved_last;
  bool whole_frames = false;  // DrawWholeFrames
  std::unique_ptr<render::Renderer> own_renderer;
  render::Renderer& renderer;
  render::Lighting lighting;
  int belt_asset = 0;
  int tube_asset = 0;
  int box_asset = 0;
  std::vector<Eigen::Vector3d> tube_vertices;  // unit tube mesh, asset frame
  double tube_asset_radius = 0.0;              // bounding radius of the unit mesh
  std::size_t tube_triangles = 0;
  std::size_t box_triangles = 0;
  std::size_t belt_triangles = 0;
  std::size_t last_triangles = 0;
  std::deque<BenchSnapshot> history;
  // Noise for every frame: twice the largest per-frame need (RGB: three samples a pixel).
  render::NoiseBank noise{StreamSeed(seed, static_cast<std::uint64_t>(RandomStream::kNoiseBank)),
                          6u * static_cast<std::size_t>(config.camera.width) * config.camera.height,
                          0.0, true};
  std::int64_t next_frame = 0;
  // The imager's exposure and gain for the next frame (auto exposure state); set when the first
  // frame is metered.
  render::ExposureSetting exposure;
  bool metered = false;
  RigTiming timing;
  render::BlurScratch blur_scratch;  // reused across frames

  static CameraIntrinsics LensIntrinsics(const CameraConfig& cc) {
    CameraIntrinsics k = IntrinsicsFromHfov(cc.width, cc.height, cc.hfov_deg);
    if (cc.lens_distortion) k.distortion = cc.distortion;
    return k;
  }

  static render::Asset Load(const TubeBenchRigConfig& c, const std::string& name) {
    return render::LoadGltfAsset((std::filesystem::path(c.assets_dir) / name).string());
  }

  Impl(const TubeBenchRigConfig& c, std::uint64_t run_seed, render::Renderer* shared)
      : config(c),
        seed(run_seed),
        world(c.world, run_seed),
        camera{LensIntrinsics(c.camera), LookAt(c.camera.position, c.camera.look_at, c.camera.up)},
        render_camera{render::PinholeRenderIntrinsics(camera.intrinsics), camera.X_WC},
        own_renderer(shared ? nullptr
                            : std::make_unique<render::Renderer>(render_camera.intrinsics.width,
                                                                 render_camera.intrinsics.height,
                                                                 c.gl_backend)),
        renderer(shared ? *shared : *own_renderer) {
    if (renderer.width() != render_camera.intrinsics.width ||
        renderer.height() != render_camera.intrinsics.height) {
      throw std::logic_error("TubeBenchRig: the shared renderer's size is not TubeBenchRenderSize");
    }
    if (shared) renderer.ClearAssets();
    if (camera.intrinsics.HasDistortion()) {
      warp = render::SharedLensWarp(camera.intrinsics, render_camera.intrinsics);
    }
    lighting = ToRenderLighting(c.lighting);
    if (c.lighting.shadows) lighting.shadow_receivers = ShadowReceivers(c);
    render::Asset belt = Load(c, c.world.belt.asset);
    render::Asset tube = Load(c, c.world.targets.asset);
    render::Asset box = Load(c, c.scenery.box_asset);
    render::ApplyTextureVariant(c.world.belt.texture_variant, &belt);
    render::ApplyTextureVariant(c.world.targets.texture_variant, &tube);
    render::ApplyTextureVariant(c.scenery.texture_variant, &box);
    belt_asset = renderer.AddAsset(belt);
    tube_asset = renderer.AddAsset(tube);
    box_asset = renderer.AddAsset(box);
    belt_triangles = belt.TriangleCount();
    tube_triangles = tube.TriangleCount();
    box_triangles = box.TriangleCount();
    for (const render::MeshPrimitive& p : tube.primitives) {
      for (std::size_t i = 0; i + 2 < p.positions.size(); i += 3) {
        tube_vertices.emplace_back(p.positions[i], p.positions[i + 1], p.positions[i + 2]);
        tube_asset_radius = std::max(tube_asset_radius, tube_vertices.back().norm());
      }
      // Through a distorting lens straight edges bow: the silhouette's extremes may lie between
      // vertices, so the truth box also projects points along every triangle edge.
      if (!warp) continue;
      const auto vertex = [&](std::uint32_t k) {
        return Eigen::Vector3d(p.positions[3 * k], p.positions[3 * k + 1], p.positions[3 * k + 2]);
      };
      for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
        for (int e = 0; e < 3; ++e) {
          const Eigen::Vector3d a = vertex(p.indices[t + e]),
                                b = vertex(p.indices[t + (e + 1) % 3]);
          for (int j = 1; j < 8; ++j) tube_vertices.push_back(a + (b - a) * (j / 8.0));
        }
      }
    }
    history.push_back(world.Snapshot());
  }

  // Sub-frames for the exposure: the nearest belt surface may move at most blur_max_step_px
  // between two of them (its image speed bounds that of everything it carries).
  int SubframeCount(double exposure_s) const {
    const CameraConfig& cc = config.camera;
    const BeltConfig& b = config.world.belt;
    std::vector<Eigen::Vector3d> corners;
    for (int i = 0; i < 8; ++i) {
      corners.emplace_back((i & 1 ? 0.5 : -0.5) * b.length, (i & 2 ? 0.5 : -0.5) * b.width,
                           b.top_z - (i & 4 ? b.thickness : 0.0));
    }
    const double v_max = b.speed + b.ripple_amplitude;
    return render::BlurSubframeCount(camera, corners, v_max, exposure_s, cc.blur_max_step_px,
                                     cc.blur_subframes);
  }

  SimTime FrameTime(std::int64_t i) const {
    return SecondsToSimTime(config.camera.first_frame_time) + TickTime(i, config.camera.fps);
  }

  // Poses at time t, interpolated between the two physics snapshots around it.
  BenchSnapshot At(SimTime t) const {
    SILBENCH_THROW_UNLESS(!history.empty() && history.front().t <= t && history.back().t >= t,
                          "snapshot history does not cover t=" + std::to_string(t));
    std::size_t k = 1;
    while (k < history.size() && history[k].t < t) ++k;
    if (k >= history.size()) return history.back();
    if (history[k].t == t) return history[k];
    const BenchSnapshot& a = history[k - 1];
    const BenchSnapshot& b = history[k];
    const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
    BenchSnapshot out;
    out.t = t;
    out.belt_position = a.belt_position + s * (b.belt_position - a.belt_position);
    out.belt_speed = a.belt_speed + s * (b.belt_speed - a.belt_speed);
    for (const TargetPose& pa : a.targets) {
      auto it = std::find_if(b.targets.begin(), b.targets.end(),
                             [&](const TargetPose& p) { return p.id == pa.id; });
      if (it == b.targets.end()) continue;  // retired within this step
      TargetPose p;
      p.id = pa.id;
      const Eigen::Quaterniond qa(pa.X_WT.linear());
      const Eigen::Quaterniond qb(it->X_WT.linear());
      p.X_WT.linear() = qa.slerp(s, qb).toRotationMatrix();
      p.X_WT.translation() = (1.0 - s) * pa.X_WT.translation() + s * it->X_WT.translation();
      out.targets.push_back(p);
    }
    return out;
  }

  void SimulateTo(SimTime t_end, SimTime keep_from) {
    while (world.time() < t_end) {
      world.Step();
      history.push_back(world.Snapshot());
    }
    while (history.size() > 2 && history[1].t <= keep_from) history.pop_front();
  }

  Eigen::Matrix4d TubeMatrix(const TargetPose& p, const TargetSpec& s) const {
    return Scaled(p.X_WT, Eigen::Vector3d(s.diameter, s.diameter, s.height));
  }

  const TargetSpec& Spec(int id) const { return schedule[static_cast<std::size_t>(id - 1)]; }
  std::vector<TargetSpec> schedule = ResolveTargets(config.world, seed);

  bool InView(const Eigen::Matrix4d& M, double radius) const {
    const Eigen::Vector3d c_W = M.block<3, 1>(0, 3);
    const Eigen::Vector3d c_C = camera.X_WC.inverse() * c_W;
    if (c_C.z() + radius < config.camera.near) return false;
    const CameraIntrinsics& k = render_camera.intrinsics;
    const double z = std::max(c_C.z(), config.camera.near);
    const double r_px = radius * std::max(k.fx, k.fy) / z + 2.0;
    const double u = k.fx * c_C.x() / z + k.cx;
    const double v = k.fy * c_C.y() / z + k.cy;
    return u + r_px >= 0 && u - r_px <= k.width && v + r_px >= 0 && v - r_px <= k.height;
  }

  // Draw list, nearest first: llvmpipe's early depth test then skips shading hidden pixels.
  std::vector<DrawItem> Items(const BenchSnapshot& s, std::size_t* triangles) const {
    std::vector<DrawItem> items;
    *triangles = 0;
    for (const TargetPose& p : s.targets) {
      const TargetSpec& spec = Spec(p.id);
      DrawItem tube;
      tube.asset = tube_asset;
      tube.X_WA = TubeMatrix(p, spec);
      const double radius = tube_asset_radius * std::max(spec.diameter, spec.height);
      if (!InView(tube.X_WA, radius)) continue;
      tube.color = spec.color.cast<float>();
      tube.instance_id = static_cast<std::uint16_t>(p.id);
      tube.casts_shadow = true;
      items.push_back(tube);
      *triangles += tube_triangles;
    }
    const BeltConfig& b = config.world.belt;
    // The moving belt is a thin textured slab on top of the conveyor's static frame: only the
    // belt surface moves (its texture scrolls with the belt), the frame's sides stand still.
    constexpr double kBeltSkin = 0.004;  // m
    DrawItem belt;
    belt.asset = belt_asset;
    belt.X_WA = BoxAt(Eigen::Vector3d(0, 0, b.top_z - 0.5 * kBeltSkin),
                      Eigen::Vector3d(b.length, b.width, kBeltSkin));
    belt.color = b.color.cast<float>();
    belt.uv_scale = Eigen::Vector2f(static_cast<float>(b.length / b.texture_tile),
                                    static_cast<float>(b.width / b.texture_tile));
    belt.uv_offset = Eigen::Vector2f(
        static_cast<float>(-std::fmod(s.belt_position, b.texture_tile) / b.texture_tile), 0.0f);
    items.push_back(belt);
    DrawItem frame;
    frame.asset = box_asset;
    frame.X_WA = BoxAt(Eigen::Vector3d(0, 0, b.top_z - kBeltSkin - 0.5 * (b.thickness - kBeltSkin)),
                       Eigen::Vector3d(b.length, b.width + 0.002, b.thickness - kBeltSkin));
    frame.color = b.frame_color.cast<float>();
    frame.is_static = true;
    items.push_back(frame);
    *triangles += belt_triangles + box_triangles;
    if (config.scenery.floor) {
      DrawItem floor;
      floor.asset = box_asset;
      floor.X_WA = BoxAt(Eigen::Vector3d(0, 0, -0.05), Eigen::Vector3d(30, 30, 0.1));
      floor.color = config.scenery.floor_color.cast<float>();
      if (config.scenery.texture_variant != 0) floor.uv_scale = Eigen::Vector2f(60.0f, 60.0f);
      floor.is_static = true;
      items.push_back(floor);
      *triangles += box_triangles;
    }
    for (std::size_t i = 0; i < config.scenery.props.size(); ++i) {
      DrawItem prop;
      prop.asset = box_asset;
      prop.X_WA = PropMatrix(config.scenery.props[i]);
      prop.color = config.scenery.props[i].color.cast<float>();
      prop.instance_id = static_cast<std::uint16_t>(kPropInstanceId + static_cast<int>(i));
      prop.is_static = true;
      items.push_back(prop);
      *triangles += box_triangles;
    }
    if (config.scenery.wall) {
      DrawItem wall;
      wall.asset = box_asset;
      wall.X_WA = BoxAt(Eigen::Vector3d(0, config.scenery.wall_y + 0.05, 2.0),
                        Eigen::Vector3d(30, 0.1, 4.0));
      wall.color = config.scenery.wall_color.cast<float>();
      if (config.scenery.texture_variant != 0) wall.uv_scale = Eigen::Vector2f(60.0f, 8.0f);
      wall.is_static = true;
      items.push_back(wall);
      *triangles += box_triangles;
    }
    return items;
  }

  FrameTruth Truth(const BenchSnapshot& s, IdImage ids) const {
    FrameTruth truth;
    truth.targets = s.targets;
    truth.belt_position = s.belt_position;
    truth.belt_speed = s.belt_speed;
    for (const TargetPose& p : s.targets) {
      const TargetSpec& spec = Spec(p.id);
      const std::optional<ObjectTruth> o = TubeTruth(
          p, spec.diameter, TubeMatrix(p, spec), tube_vertices, camera, config.camera.near, ids);
      if (o) truth.objects.push_back(*o);
    }
    truth.ids = std::move(ids);
    return truth;
  }

  // The longest exposure the camera may take (the auto exposure's limit, or the set one).
  SimTime LongestExposure() const {
    const CameraConfig& cc = config.camera;
    const double ms = cc.exposure_mode == render::ExposureMode::kAuto
                          ? std::min(cc.auto_exposure.max_ms, 1000.0 / cc.fps)
                          : cc.exposure_ms;
    return static_cast<SimTime>(std::llround(ms * 1e6));
  }

  double ExposureScale(const render::ExposureSetting& s) const {
    return render::ExposureScale(config.camera.imager, config.lighting.illuminance_lux, s);
  }

  // The first frame's exposure: the set one (manual), or the one the auto exposure converges to
  // on this scene (a render at scale 1 metered against the target).
  render::ExposureSetting MeterFirstFrame(SimTime t_c) {
    const CameraConfig& cc = config.camera;
    const render::ExposureSetting set{cc.exposure_ms * 1e-3, cc.gain};
    if (cc.exposure_mode == render::ExposureMode::kManual) return set;
    SimulateTo(t_c, t_c - LongestExposure());
    std::size_t tris = 0;
    render::RenderOutput probe;
    renderer.Render(render_camera, cc.near, cc.far, Items(At(t_c), &tris), lighting,
                    render::RenderRequest{true, false, false, {}}, &probe);
    if (warp) {
      ImageRgb8 seen;
      warp->Rgb(probe.rgb, &seen);
      probe.rgb = std::move(seen);
    }
    const double scale = render::ScaleForTarget(probe.rgb, cc.auto_exposure.target);
    const bool shutter = cc.exposure_mode == render::ExposureMode::kShutterPriority;
    const double longest = 1e-9 * static_cast<double>(LongestExposure());
    return render::SettingForScale(cc.imager, config.lighting.illuminance_lux, scale,
                                   shutter ? set.exposure_s : cc.auto_exposure.min_ms * 1e-3,
                                   shutter ? set.exposure_s : longest);
  }

  // The sub-frames of an exposure [t0, t0 + exposure] (render/motion_blur.h): their items (the
  // capture's own as the middle one when n is odd) and the band of rows their moving items and
  // shadows stay in.
  render::SubframePlan PlanSubframes(int n, SimTime t0, SimTime exposure,
                                     std::vector<render::DrawItem> items_c,
                                     const render::Lighting& light) {
    const int height = render_camera.intrinsics.height;
    render::SubframePlan s;
    s.mid = n % 2 == 1 ? n / 2 : -1;
    render::RowBand band{height, 0};
    for (int i = 0; i < n; ++i) {
      const SimTime t = render::SubframeTime(t0, exposure, i, n);
      std::size_t tris = 0;
      s.items.push_back(i == s.mid ? std::move(items_c) : Items(At(t), &tris));
      const render::RowBand r =
          renderer.DynamicRows(render_camera, config.camera.near, s.items.back(), light);
      if (r.end > r.begin) {
        band.begin = std::min(band.begin, r.begin);
        band.end = std::max(band.end, r.end);
      }
    }
    if (band.end > band.begin) s.band = band;
    return s;
  }

  // The fast blur's plan (render/motion_blur.h FastBlurInto): the rows the moving items and
  // their shadows cover at the exposure's start, capture and end, and how each moves in it.
  render::RowBand PlanFastBlur(SimTime t0, SimTime exposure,
                               const std::vector<render::DrawItem>& items_c,
                               const render::Lighting& light, render::BlurMotion* motion) const {
    const BenchSnapshot a = At(t0), b = At(t0 + exposure);
    const int height = render_camera.intrinsics.height;
    render::RowBand band{height, 0};
    std::size_t tris = 0;
    for (const std::vector<render::DrawItem>& items : {Items(a, &tris), items_c, Items(b, &tris)}) {
      const render::RowBand r =
          renderer.DynamicRows(render_camera, config.camera.near, items, light);
      if (r.end > r.begin) band = {std::min(band.begin, r.begin), std::max(band.end, r.end)};
    }
    motion->by_id.clear();
    motion->other = Eigen::Vector3d(b.belt_position - a.belt_position, 0.0, 0.0);
    for (const TargetPose& pa : a.targets) {
      for (const TargetPose& pb : b.targets) {
        if (pb.id != pa.id || pa.id <= 0) continue;
        const auto id = static_cast<std::size_t>(pa.id);
        if (motion->by_id.size() <= id) motion->by_id.resize(id + 1, motion->other);
        motion->by_id[id] = pb.X_WT.translation() - pa.X_WT.translation();
      }
    }
    return band.end > band.begin ? band : render::RowBand{0, 0};
  }

  // The sensor's images from what the lens formed: the auto exposure's next setting from their
  // level, the imager's noise on the colour, the depth camera's on the depth.
  void Sense(const render::RenderOutput& seen, const render::ExposureSetting& setting,
             std::int64_t index, SensorFrame* sensor) {
    const CameraConfig& cc = config.camera;
    exposure =
        render::NextExposure(cc.imager, cc.auto_exposure, cc.exposure_mode,
                             config.lighting.illuminance_lux, setting, render::MeanLevel(seen.rgb));
    const auto stream = [&](RandomStream s) {
      return StreamSeed(seed, static_cast<std::uint64_t>(s), static_cast<std::uint64_t>(index));
    };
    const std::array<std::uint16_t, 256> sigma =
        render::NoiseSigmaQ8(cc.imager, setting.gain, cc.rgb_noise_std);
    if (sigma[255] > 0) {
      render::ApplyImagerNoise(
          sigma, noise.GaussianQ12(stream(RandomStream::kRgbNoise), seen.rgb.data.size()), seen.rgb,
          &sensor->rgb);
    } else {
      sensor->rgb = seen.rgb;
    }
    sensor->depth = seen.depth;
    render::ApplyDepthNoise(
        cc.depth, noise.Gaussian(stream(RandomStream::kDepthNoise), sensor->depth.data.size()),
        &sensor->depth);
  }

  RigFrame Next() {
    const std::int64_t index = next_frame++;
    const SimTime t_c = FrameTime(index);
    const CameraConfig& cc = config.camera;
    const auto wall0 = std::chrono::steady_clock::now();
    if (!metered) {
      exposure = MeterFirstFrame(t_c);
      metered = true;
    }
    const render::ExposureSetting setting = exposure;
    const SimTime t_exp = static_cast<SimTime>(std::llround(setting.exposure_s * 1e9));
    const bool blur = cc.motion_blur && cc.blur_subframes > 1 && t_exp > 0;
    const SimTime t0 = t_c - t_exp / 2;
    SimulateTo(t_c + (t_exp - t_exp / 2), blur ? t0 : t_c);
    const auto wall1 = std::chrono::steady_clock::now();
    timing.physics_s += std::chrono::duration<double>(wall1 - wall0).count();

    RigFrame frame;
    frame.sensor.index = index;
    frame.sensor.t_capture = t_c;
    frame.sensor.camera = camera;
    frame.sensor.belt_speed_encoder_mps = world.EncoderSpeed();
    frame.sensor.exposure_s = setting.exposure_s;
    frame.sensor.gain = setting.gain;

    // The exposure scales the light the renderer sees (one float multiply in the shader); the
    // cached static layer stays valid while the auto exposure holds its setting.
    render::Lighting light = lighting;
    const float scale = static_cast<float>(ExposureScale(setting));
    light.sun_color *= scale;
    light.ambient *= scale;
    const BenchSnapshot at_c = At(t_c);
    const bool fast = blur && cc.blur_method == CameraConfig::BlurMethod::kFast;
    const int n = blur && !fast ? SubframeCount(setting.exposure_s) : 1;
    std::vector<render::DrawItem> items_c = Items(at_c, &last_triangles);
    // Rows that differ from the static scenery this frame: where the moving items are at the
    // capture and in every sub-frame. The frame's images are kept from the last one and only the
    // rows that changed since (what moved then or moves now) are drawn, read and warped again;
    // the renderer draws the whole frame when its static layer changed (a new exposure).
    const render::RowBand moved_c = renderer.DynamicRows(render_camera, cc.near, items_c, light);
    render::SubframePlan subframes;
    render::BlurMotion fast_motion;
    if (fast) {
      subframes.band = PlanFastBlur(t0, t_exp, items_c, light, &fast_motion);
    } else if (blur) {
      subframes = PlanSubframes(n, t0, t_exp, items_c, light);
    }
    const int height = render_camera.intrinsics.height;
    if (blur && whole_frames) subframes.band = {0, height};
    const render::RowBand moved = Hull(moved_c, subframes.band);
    render::RenderRequest req;
    req.rgb = !blur || fast || n % 2 == 1;
    if (moved_last && !whole_frames) req.rows = Hull(moved, *moved_last);  // else the whole frame
    req.whole_if_static_redrawn = true;
    render::RenderOutput& drawn = pinhole_out;
    const render::RowBand fresh =
        renderer.Render(render_camera, cc.near, cc.far, items_c, light, req, &drawn);
    const auto wall2 = std::chrono::steady_clock::now();
    timing.whole_frames += fresh.begin == 0 && fresh.end == height;
    if (fast) {
      render::FastBlurInto(render_camera, subframes.band, drawn.depth, drawn.ids,
                           renderer.StaticLayer(cc.near, cc.far), fast_motion, &drawn.rgb);
    } else if (blur) {
      render::BlurInto(renderer, render_camera, cc.near, cc.far, subframes, fresh, light,
                       &blur_scratch, &drawn);
    }
    const auto wall3 = std::chrono::steady_clock::now();
    moved_last = moved;
    render::RenderOutput& seen = warp ? lens_out : pinhole_out;
    if (warp) {  // the lens forms the image the sensor sees
      int b = 0, e = -1;
      if (fresh.begin != 0 || fresh.end != height)
        warp->RowsReading(fresh.begin, fresh.end, &b, &e);
      warp->Rgb(drawn.rgb, &lens_out.rgb, b, e);
      warp->Depth(drawn.depth, &lens_out.depth, b, e);
      warp->Ids(drawn.ids, &lens_out.ids, b, e);
    }
    const auto wall4 = std::chrono::steady_clock::now();
    Sense(seen, setting, index, &frame.sensor);
    const auto wall5 = std::chrono::steady_clock::now();
    frame.truth = Truth(at_c, seen.ids);
    const auto wall6 = std::chrono::steady_clock::now();
    const auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    timing.capture_s += s(wall1, wall2);
    timing.blur_s += s(wall2, wall3);
    timing.lens_s += s(wall3, wall4);
    timing.noise_s += s(wall4, wall5);
    timing.truth_s += s(wall5, wall6);
    timing.render_s += s(wall1, wall6);
    return frame;
  }
};

TubeBenchRig::TubeBenchRig(const TubeBenchRigConfig& config, std::uint64_t seed,
                           render::Renderer* shared)
    : impl_(std::make_unique<Impl>(RequireValid(config, "TubeBenchRigConfig"), seed, shared)) {}
TubeBenchRig::~TubeBenchRig() = default;
RigFrame TubeBenchRig::NextFrame() { return impl_->Next(); }
void TubeBenchRig::DrawWholeFrames(bool whole) { impl_->whole_frames = whole; }
SimTime TubeBenchRig::FrameTime(std::int64_t index) const { return impl_->FrameTime(index); }
std::int64_t TubeBenchRig::next_frame_index() const { return impl_->next_frame; }
const CameraModel& TubeBenchRig::camera() const { return impl_->camera; }
const BenchWorld& TubeBenchRig::world() const { return impl_->world; }
BenchWorld& TubeBenchRig::world() { return impl_->world; }
std::string TubeBenchRig::RendererDescription() const { return impl_->renderer.Description(); }
std::size_t TubeBenchRig::SceneTriangleCount() const { return impl_->last_triangles; }
const RigTiming& TubeBenchRig::timing() const { return impl_->timing; }
int TubeBenchRig::BlurSubframes() const {
  const CameraConfig& cc = impl_->config.camera;
  if (cc.motion_blur && cc.blur_method == CameraConfig::BlurMethod::kFast) return 1;
  return cc.motion_blur && cc.blur_subframes > 1 ? impl_->SubframeCount(impl_->exposure.exposure_s)
                                                 : 1;
}

RenderSize TubeBenchRenderSize(const CameraConfig& camera) {
  CameraIntrinsics k = IntrinsicsFromHfov(camera.width, camera.height, camera.hfov_deg);
  if (camera.lens_distortion) k.distortion = camera.distortion;
  const CameraIntrinsics pinhole = render::PinholeRenderIntrinsics(k);
  return {pinhole.width, pinhole.height};
}

}  // namespace silbench::sim
