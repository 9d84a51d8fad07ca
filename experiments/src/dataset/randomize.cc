// Domain randomisation of a dataset unit's scene (docs/commands/dataset.md): lighting, colours,
// textures, belt speed, tube sizes and places, camera pose, distractors, occluders, noise.
#include <algorithm>
#include <cmath>

#include "dataset/dataset_internal.h"
#include "silbench/core/random.h"
#include "silbench/core/units.h"

namespace silbench::experiments::dataset_detail {
namespace {

Eigen::Vector3d RandomColor(Rng& rng, const Range& value) {
  return Eigen::Vector3d(rng.U(value), rng.U(value), rng.U(value));
}

Eigen::Vector3d Jitter(const Eigen::Vector3d& c, double j, Rng& rng) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = std::clamp(c[i] * (1.0 + rng.U(-j, j)), 0.0, 1.0);
  return out;
}

// Sunny, cloudy or back-lit; `towards_camera` is the direction from the targets to the camera.
sim::LightingConfig DrawLighting(const LightRandomization& z, const Eigen::Vector3d& towards_camera,
                                 Rng& rng, json* used) {
  const LightMode mode = z.modes[static_cast<std::size_t>(rng.I(0, int(z.modes.size()) - 1))];
  const double k = rng.U(z.intensity), w = rng.U(z.warmth);
  Eigen::Vector3d dir;
  double sun = 0.0, ambient = 0.0;
  const Eigen::Vector3d away = Eigen::Vector3d(-towards_camera.x(), -towards_camera.y(), 0.0)
                                   .normalized();  // horizontal, from the camera's side
  const Eigen::Vector3d side = away.cross(Eigen::Vector3d::UnitZ());
  if (mode == LightMode::kSunny) {
    dir = away * rng.U(0.2, 1.0) + side * rng.U(-1.0, 1.0) -
          Eigen::Vector3d::UnitZ() * rng.U(0.4, 1.5);
    sun = 0.95;
    ambient = 0.28;
  } else if (mode == LightMode::kCloudy) {
    dir = away * rng.U(-0.3, 0.3) + side * rng.U(-0.3, 0.3) - Eigen::Vector3d::UnitZ();
    sun = 0.35;
    ambient = 0.62;
  } else {  // backlit: the light travels from behind the targets towards the camera
    dir = -away * rng.U(0.6, 1.0) + side * rng.U(-0.4, 0.4) -
          Eigen::Vector3d::UnitZ() * rng.U(0.2, 0.8);
    sun = 1.1;
    ambient = 0.22;
  }
  sim::LightingConfig l;
  l.sun_direction = dir.normalized();
  const Eigen::Vector3d tint(1.0 + w, 1.0, 1.0 - w);
  l.sun_color = ((sun * k) * tint).cwiseMin(4.0);  // the scene's limit
  l.ambient = Eigen::Vector3d::Constant(ambient * k)
                  .cwiseProduct(Eigen::Vector3d(1.0 + 0.3 * w, 1.0, 1.0 - 0.3 * w))
                  .cwiseMin(4.0);
  *used = {{"mode", LightModeName(mode)},
           {"intensity", k},
           {"warmth", w},
           {"sun_direction", Vec(l.sun_direction)},
           {"sun_color", Vec(l.sun_color)},
           {"ambient", Vec(l.ambient)}};
  return l;
}

// A non-zero procedural texture variant with probability p, else 0 (the asset's texture).
std::uint64_t TextureVariant(Rng& rng, double p) {
  const bool use = rng.P(p);
  const std::uint64_t v = rng.g() | 1u;
  return use ? v : 0;
}

json PropJson(const sim::PropConfig& p) {
  return {{"asset", sim::PropAssetName(p.shape)},
          {"position", Vec(p.position)},
          {"size", Vec(p.size)},
          {"yaw_deg", p.yaw_deg},
          {"pitch_deg", p.pitch_deg},
          {"color", Vec(p.color)}};
}

// Belt travel at time t of a smoothstep ramp to speed v over ramp_time T.
double Travel(double t, double v, double T) {
  if (T <= 0.0) return v * t;
  if (t >= T) return v * (0.5 * T + (t - T));
  const double u = t / T;
  return v * T * (u * u * u - 0.5 * u * u * u * u);
}

// The tubes of a sequence: those that pass through the view while it is recorded.
void PlaceTubes(const TubeBenchConfig& base, const DatasetRandomization& z, Rng& rng,
                TubeBenchConfig* out, json* used) {
  TubeBenchConfig& c = *out;
  json& u = *used;
  const DatasetConfig& d = base.dataset;
  if (z.targets.enabled) {
    const double fps = c.rig.camera.fps;
    const double t0 = c.rig.camera.first_frame_time;
    const double t1 = t0 + (d.frames_per_sequence - 1) / fps;
    const double s0 = Travel(t0, c.rig.world.belt.speed, c.rig.world.belt.ramp_time);
    const double s1 = Travel(t1, c.rig.world.belt.speed, c.rig.world.belt.ramp_time);
    const double dist = std::max(0.2, std::abs(c.rig.camera.position.y()));
    const double half = dist * std::tan(0.5 * c.rig.camera.hfov_deg * kPi / 180.0) + 0.2;
    const double lo = std::max(-half - s1, -0.5 * c.rig.world.belt.length + 0.2);
    const double hi = std::min(half - s0, 0.5 * c.rig.world.belt.length - 0.2);
    c.rig.world.targets.list.clear();
    double x = lo + rng.U(0.0, z.targets.spacing.max);
    double prev_d = 0.0;
    while (x <= hi && c.rig.world.targets.list.size() < 60) {
      sim::TargetSpec t = base.rig.world.targets.tube;
      t.diameter = std::min(rng.U(z.targets.diameter), c.rig.world.belt.width - 0.02);
      x += 0.5 * (prev_d + t.diameter);
      if (x > hi) break;
      t.x = x;
      const double room = std::max(0.0, 0.5 * c.rig.world.belt.width - 0.5 * t.diameter - 0.01);
      const double lat = std::min(z.targets.lateral, room);
      t.y = rng.U(-lat, lat);
      if (z.colors.enabled) t.color = Jitter(t.color, z.colors.target_jitter, rng);
      c.rig.world.targets.list.push_back(t);
      prev_d = t.diameter;
      x += rng.U(z.targets.spacing);
    }
    if (c.rig.world.targets.list.empty()) {
      sim::TargetSpec t = base.rig.world.targets.tube;
      t.x = 0.5 * (lo + hi);
      c.rig.world.targets.list.push_back(t);
    }
    json tubes = json::array();
    for (const sim::TargetSpec& t : c.rig.world.targets.list) {
      tubes.push_back({{"x", t.x}, {"y", t.y}, {"diameter", t.diameter}, {"color", Vec(t.color)}});
    }
    u["targets"] = tubes;
  } else if (z.colors.enabled) {
    sim::TargetSpec& tube = c.rig.world.targets.tube;
    tube.color = Jitter(tube.color, z.colors.target_jitter, rng);
    for (sim::TargetSpec& t : c.rig.world.targets.list)
      t.color = Jitter(t.color, z.colors.target_jitter, rng);
  }
}

// Distractor boxes beside and behind the belt, occluding posts in front of it.
json AddTubeProps(const DatasetRandomization& z, Rng& rng, TubeBenchConfig* out) {
  TubeBenchConfig& c = *out;
  json props = json::array();
  if (z.distractors.enabled) {
    const int n = rng.I(z.distractors.min, z.distractors.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      p.size = Eigen::Vector3d(rng.U(0.1, 0.5), rng.U(0.1, 0.4), rng.U(0.1, 0.7));
      const double y_lo = 0.5 * c.rig.world.belt.width + 0.1 + 0.5 * p.size.y();
      const double y_hi = std::max(y_lo, c.rig.scenery.wall_y - 0.05 - 0.5 * p.size.y());
      p.position = Eigen::Vector3d(rng.U(-1.5, 1.5), rng.U(y_lo, y_hi), 0.5 * p.size.z());
      p.yaw_deg = rng.U(0.0, 90.0);
      p.color = RandomColor(rng, z.colors.background_value);
      c.rig.scenery.props.push_back(p);
      props.push_back(PropJson(p));
    }
  }
  if (z.occluders.enabled) {
    // Posts (stakes, trunks of another row) between the camera and the belt.
    const int n = rng.I(z.occluders.min, z.occluders.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      const double w = rng.U(0.02, 0.07);
      p.size = Eigen::Vector3d(w, w, 2.0);
      const double f = rng.U(0.3, 0.7);
      const sim::CameraConfig& cam = c.rig.camera;
      const Eigen::Vector3d along = cam.position + f * (cam.look_at - cam.position);
      const double half =
          f * std::abs(cam.position.y()) * std::tan(0.5 * cam.hfov_deg * kPi / 180.0);
      p.position = Eigen::Vector3d(along.x() + rng.U(-half, half), along.y(), 1.0);
      p.color = RandomColor(rng, Range{0.15, 0.55});
      c.rig.scenery.props.push_back(p);
      props.push_back(PropJson(p));
    }
  }
  return props;
}

}  // namespace

// One unit's scene on the tube bench: the randomisation of the sequence.
TubeBenchConfig RandomizeTube(const TubeBenchConfig& base, std::uint64_t unit_seed, json* used) {
  TubeBenchConfig c = base;
  c.seed = unit_seed;
  const DatasetConfig& d = base.dataset;
  const DatasetRandomization& z = d.randomize;
  Rng rng(StreamSeed(unit_seed, kRandomizeStream));
  c.rig.camera.fps =
      base.rig.camera.fps / d.frame_stride;  // the unit's camera runs at the dataset rate
  c.dataset.frame_stride = 1;
  json& u = *used;
  if (z.belt_speed.enabled) c.rig.world.belt.speed = rng.U(z.belt_speed.speed);
  u["belt_speed"] = c.rig.world.belt.speed;
  if (z.sensor_noise.enabled) {
    c.rig.camera.rgb_noise_std = rng.U(z.sensor_noise.rgb_std);
    c.rig.camera.depth.subpixel = rng.U(z.sensor_noise.depth_subpixel);
    c.rig.camera.exposure_ms =
        std::min({rng.U(z.sensor_noise.exposure_ms), 1000.0 / c.rig.camera.fps,
                  2000.0 * c.rig.camera.first_frame_time});
    // The drawn exposure holds; the camera's auto exposure sets the gain (so a short exposure
    // is a noisy one, as on the sensor).
    if (c.rig.camera.exposure_mode == sim::render::ExposureMode::kAuto) {
      c.rig.camera.exposure_mode = sim::render::ExposureMode::kShutterPriority;
    }
  }
  u["sensor"] = {{"rgb_noise_std", c.rig.camera.rgb_noise_std},
                 {"depth_subpixel", c.rig.camera.depth.subpixel},
                 {"exposure_ms", c.rig.camera.exposure_ms}};
  if (z.camera_pose.enabled) {
    const double p = z.camera_pose.position, l = z.camera_pose.look_at;
    c.rig.camera.position += Eigen::Vector3d(rng.U(-p, p), rng.U(-p, p), rng.U(-p, p));
    c.rig.camera.look_at += Eigen::Vector3d(rng.U(-l, l), rng.U(-l, l), rng.U(-l, l));
  }
  u["camera"] = {{"position", Vec(c.rig.camera.position)}, {"look_at", Vec(c.rig.camera.look_at)}};
  if (z.lighting.enabled) {
    c.rig.lighting =
        DrawLighting(z.lighting, (c.rig.camera.position - c.rig.camera.look_at).normalized(), rng,
                     &u["lighting"]);
  }
  if (z.colors.enabled && z.colors.background) {
    c.rig.world.belt.color = RandomColor(rng, z.colors.background_value);
    c.rig.world.belt.frame_color = RandomColor(rng, z.colors.background_value);
    c.rig.scenery.floor_color = RandomColor(rng, z.colors.background_value);
    c.rig.scenery.wall_color = RandomColor(rng, z.colors.background_value);
    u["colors"] = {{"belt", Vec(c.rig.world.belt.color)},
                   {"frame", Vec(c.rig.world.belt.frame_color)},
                   {"floor", Vec(c.rig.scenery.floor_color)},
                   {"wall", Vec(c.rig.scenery.wall_color)}};
  }
  if (z.textures.enabled) {
    c.rig.world.belt.texture_tile =
        std::min(100.0, c.rig.world.belt.texture_tile * rng.U(z.textures.scale));
    // A procedural texture (or, a quarter of the time, the asset's own) per surface kind.
    c.rig.world.belt.texture_variant = TextureVariant(rng, 0.75);
    c.rig.world.targets.texture_variant = TextureVariant(rng, 0.75);
    c.rig.scenery.texture_variant = TextureVariant(rng, 0.75);
  }
  u["textures"] = {{"belt_texture_tile", c.rig.world.belt.texture_tile},
                   {"belt_variant", c.rig.world.belt.texture_variant},
                   {"tube_variant", c.rig.world.targets.texture_variant},
                   {"box_variant", c.rig.scenery.texture_variant}};

  PlaceTubes(base, z, rng, &c, &u);
  u["props"] = AddTubeProps(z, rng, &c);
  try {
    c.Validate();
  } catch (const ConfigError& e) {
    throw std::runtime_error("the randomised scene of unit seed " + std::to_string(unit_seed) +
                             " is invalid at " + e.key() + ": " + e.message() +
                             " (narrow the dataset.randomize ranges)");
  }
  return c;
}

// One view of a litchi cluster: lighting, backdrop, camera positions, noise, colours, props.
LitchiBenchConfig RandomizeLitchi(const LitchiBenchConfig& base, std::uint64_t view_seed,
                                  const Eigen::Vector3d& cluster_centre,
                                  std::vector<sim::ClusterSpec>* specs, json* used) {
  LitchiBenchConfig c = base;
  const DatasetConfig& d = base.dataset;
  const DatasetRandomization& z = d.randomize;
  Rng rng(StreamSeed(view_seed, kRandomizeStream));
  json& u = *used;
  if (z.sensor_noise.enabled) {
    c.rig.stereo.rgb_noise_std = rng.U(z.sensor_noise.rgb_std);
    c.rig.rgbd.rgb_noise_std = rng.U(z.sensor_noise.rgb_std);
    c.rig.rgbd.depth.subpixel = rng.U(z.sensor_noise.depth_subpixel);
  }
  u["sensor"] = {{"stereo_rgb_noise_std", c.rig.stereo.rgb_noise_std},
                 {"rgbd_rgb_noise_std", c.rig.rgbd.rgb_noise_std},
                 {"rgbd_depth_subpixel", c.rig.rgbd.depth.subpixel}};
  if (z.camera_pose.enabled) {
    const double p = z.camera_pose.position;
    const Eigen::Vector3d shift(rng.U(-p, p), rng.U(-p, p), rng.U(-p, p));
    c.rig.stereo.position += shift;
    c.rig.rgbd.position += shift;
  }
  u["camera"] = {{"stereo_position", Vec(c.rig.stereo.position)},
                 {"rgbd_position", Vec(c.rig.rgbd.position)}};
  const Eigen::Vector3d cam =
      d.camera == DatasetCamera::kRgbd ? c.rig.rgbd.position
      : d.camera == DatasetCamera::kRight
          ? c.rig.stereo.position + Eigen::Vector3d(c.rig.stereo.baseline, 0, 0)
          : c.rig.stereo.position;
  if (z.lighting.enabled) {
    c.rig.lighting =
        DrawLighting(z.lighting, (cam - cluster_centre).normalized(), rng, &u["lighting"]);
  }
  if (z.textures.enabled) {
    c.rig.fruit_texture_variant = TextureVariant(rng, 0.5);
    c.rig.background_texture_variant = TextureVariant(rng, 0.75);
  }
  u["textures"] = {{"fruit_variant", c.rig.fruit_texture_variant},
                   {"background_variant", c.rig.background_texture_variant}};
  if (z.colors.enabled) {
    for (sim::ClusterSpec& spec : *specs)
      for (sim::FruitSpec& f : spec.fruits) f.color = Jitter(f.color, z.colors.target_jitter, rng);
    if (z.colors.background) c.rig.background_color = RandomColor(rng, z.colors.background_value);
    json fruits = json::array();
    for (const sim::ClusterSpec& spec : *specs)
      for (const sim::FruitSpec& f : spec.fruits) fruits.push_back(Vec(f.color));
    u["colors"] = {{"fruits", fruits}, {"background", Vec(c.rig.background_color)}};
  }
  json props = json::array();
  if (z.distractors.enabled) {
    const int n = rng.I(z.distractors.min, z.distractors.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      p.size = Eigen::Vector3d(rng.U(0.05, 0.3), rng.U(0.05, 0.3), rng.U(0.05, 0.3));
      p.position =
          cluster_centre + Eigen::Vector3d(rng.U(-0.6, 0.6), rng.U(0.25, 0.85), rng.U(-0.6, 0.3));
      p.yaw_deg = rng.U(0.0, 90.0);
      p.color = RandomColor(rng, z.colors.background_value);
      c.rig.props.push_back(p);
      props.push_back(PropJson(p));
    }
  }
  if (z.occluders.enabled) {
    // Leaves between the camera and the cluster.
    const int n = rng.I(z.occluders.min, z.occluders.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      p.shape = sim::PropShape::kLeaf;
      const double len = rng.U(0.06, 0.12);
      p.size = Eigen::Vector3d(len, 0.45 * len, 1.0);
      const double f = rng.U(0.45, 0.8);
      p.position = cam + f * (cluster_centre - cam) +
                   Eigen::Vector3d(rng.U(-0.07, 0.07) - 0.5 * len, 0.0, rng.U(-0.07, 0.07));
      p.yaw_deg = rng.U(-30.0, 30.0);
      p.pitch_deg = rng.U(60.0, 120.0);
      p.color = Jitter(base.world.cluster.leaf_color, 0.2, rng);
      c.rig.props.push_back(p);
      props.push_back(PropJson(p));
    }
  }
  u["props"] = props;
  try {
    c.Validate();
  } catch (const ConfigError& e) {
    throw std::runtime_error("the randomised scene of view seed " + std::to_string(view_seed) +
                             " is invalid at " + e.key() + ": " + e.message() +
                             " (narrow the dataset.randomize ranges)");
  }
  return c;
}
}  // namespace silbench::experiments::dataset_detail
