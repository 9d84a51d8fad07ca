// Domain randomisation of a dataset unit's scene (docs/commands/dataset.md): lighting, colours,
// textures, belt speed, tube sizes and places, camera pose, distractors, occluders, noise. Each
// draw becomes a scene key and its value (`belt.speed=0.43`), and the unit's scene is the scene
// file loaded with them after the command's own --set values: the path sweeps and calibrate use,
// so a draw is checked, reported and named as a scene file names it.
#include <algorithm>
#include <cmath>

#include "dataset/dataset_internal.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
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

// A JSON value as YAML flow text the scene loader reads back to the same numbers (JSON's
// shortest round-trip form of each double).
std::string YamlFlow(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  std::string out;
  if (v.is_array()) {
    for (const json& item : v) out += (out.empty() ? "" : ", ") + YamlFlow(item);
    return "[" + out + "]";
  }
  if (v.is_object()) {
    for (const auto& [key, item] : v.items()) {
      out += (out.empty() ? "" : ", ") + key + ": " + YamlFlow(item);
    }
    return "{" + out + "}";
  }
  return v.dump();
}

// Sunny, cloudy or back-lit; `towards_camera` is the direction from the targets to the camera.
// The whole lighting section (illuminance and shadows at their defaults); the mode and factors
// drawn go to *drawn.
json DrawLighting(const bench::LightRandomization& z, const Eigen::Vector3d& towards_camera,
                  Rng& rng, json* drawn) {
  const bench::LightMode mode =
      z.modes[static_cast<std::size_t>(rng.I(0, int(z.modes.size()) - 1))];
  const double k = rng.U(z.intensity), w = rng.U(z.warmth);
  Eigen::Vector3d dir;
  double sun = 0.0, ambient = 0.0;
  const Eigen::Vector3d away = Eigen::Vector3d(-towards_camera.x(), -towards_camera.y(), 0.0)
                                   .normalized();  // horizontal, from the camera's side
  const Eigen::Vector3d side = away.cross(Eigen::Vector3d::UnitZ());
  if (mode == bench::LightMode::kSunny) {
    dir = away * rng.U(0.2, 1.0) + side * rng.U(-1.0, 1.0) -
          Eigen::Vector3d::UnitZ() * rng.U(0.4, 1.5);
    sun = 0.95;
    ambient = 0.28;
  } else if (mode == bench::LightMode::kCloudy) {
    dir = away * rng.U(-0.3, 0.3) + side * rng.U(-0.3, 0.3) - Eigen::Vector3d::UnitZ();
    sun = 0.35;
    ambient = 0.62;
  } else {  // backlit: the light travels from behind the targets towards the camera
    dir = -away * rng.U(0.6, 1.0) + side * rng.U(-0.4, 0.4) -
          Eigen::Vector3d::UnitZ() * rng.U(0.2, 0.8);
    sun = 1.1;
    ambient = 0.22;
  }
  const sim::LightingConfig defaults;
  const Eigen::Vector3d tint(1.0 + w, 1.0, 1.0 - w);
  const Eigen::Vector3d sun_color = ((sun * k) * tint).cwiseMin(4.0);  // the scene's limit
  const Eigen::Vector3d ambient_color =
      Eigen::Vector3d::Constant(ambient * k)
          .cwiseProduct(Eigen::Vector3d(1.0 + 0.3 * w, 1.0, 1.0 - 0.3 * w))
          .cwiseMin(4.0);
  *drawn = {{"mode", bench::LightModeName(mode)}, {"intensity", k}, {"warmth", w}};
  return {{"sun_direction", Vec(dir.normalized())},
          {"sun_color", Vec(sun_color)},
          {"ambient", Vec(ambient_color)},
          {"illuminance_lux", defaults.illuminance_lux},
          {"shadows", defaults.shadows}};
}

// A non-zero procedural texture variant with probability p, else 0 (the asset's texture).
std::uint64_t TextureVariant(Rng& rng, double p) {
  const bool use = rng.P(p);
  const std::uint64_t v = rng.g() | 1u;
  return use ? v : 0;
}

// A prop as the scene keys scenery.props[i] / props[i] write it.
json PropJson(const sim::PropConfig& p, bool shape) {
  json j = {{"position", Vec(p.position)},
            {"size", Vec(p.size)},
            {"yaw_deg", p.yaw_deg},
            {"pitch_deg", p.pitch_deg},
            {"color", Vec(p.color)}};
  if (shape) j["shape"] = p.shape == sim::PropShape::kLeaf ? "leaf" : "box";
  return j;
}

json PropsJson(const std::vector<sim::PropConfig>& props, bool shape) {
  json list = json::array();
  for (const sim::PropConfig& p : props) list.push_back(PropJson(p, shape));
  return list;
}

json TubeJson(const sim::TargetSpec& t) {
  return {{"x", t.x},           {"y", t.y},       {"diameter", t.diameter},
          {"height", t.height}, {"mass", t.mass}, {"color", Vec(t.color)}};
}

// Belt travel at time t of a smoothstep ramp to speed v over ramp_time T.
double Travel(double t, double v, double T) {
  if (T <= 0.0) return v * t;
  if (t >= T) return v * (0.5 * T + (t - T));
  const double u = t / T;
  return v * T * (u * u * u - 0.5 * u * u * u * u);
}

// What the unit's camera and belt are after the draws before the tubes and props.
struct UnitRig {
  double fps = 0.0, speed = 0.0;
  Eigen::Vector3d position, look_at;
};

// The tubes of a sequence: those that pass through the view while it is recorded; the
// targets.* keys.
void PlaceTubes(const bench::TubeBenchConfig& base, const UnitRig& u, Rng& rng, json* set) {
  const bench::DatasetConfig& d = base.dataset;
  const bench::DatasetRandomization& z = d.randomize;
  const sim::BeltConfig& belt = base.rig.world.belt;
  const sim::CameraConfig& cam = base.rig.camera;
  if (z.targets.enabled) {
    const double t0 = cam.first_frame_time;
    const double t1 = t0 + (d.frames_per_sequence - 1) / u.fps;
    const double s0 = Travel(t0, u.speed, belt.ramp_time);
    const double s1 = Travel(t1, u.speed, belt.ramp_time);
    const double dist = std::max(0.2, std::abs(u.position.y()));
    const double half = dist * std::tan(0.5 * cam.hfov_deg * kPi / 180.0) + 0.2;
    const double lo = std::max(-half - s1, -0.5 * belt.length + 0.2);
    const double hi = std::min(half - s0, 0.5 * belt.length - 0.2);
    std::vector<sim::TargetSpec> list;
    double x = lo + rng.U(0.0, z.targets.spacing.max);
    double prev_d = 0.0;
    while (x <= hi && list.size() < 60) {
      sim::TargetSpec t = base.rig.world.targets.tube;
      t.diameter = std::min(rng.U(z.targets.diameter), belt.width - 0.02);
      x += 0.5 * (prev_d + t.diameter);
      if (x > hi) break;
      t.x = x;
      const double room = std::max(0.0, 0.5 * belt.width - 0.5 * t.diameter - 0.01);
      const double lat = std::min(z.targets.lateral, room);
      t.y = rng.U(-lat, lat);
      if (z.colors.enabled) t.color = Jitter(t.color, z.colors.target_jitter, rng);
      list.push_back(t);
      prev_d = t.diameter;
      x += rng.U(z.targets.spacing);
    }
    if (list.empty()) {
      sim::TargetSpec t = base.rig.world.targets.tube;
      t.x = 0.5 * (lo + hi);
      list.push_back(t);
    }
    json tubes = json::array();
    for (const sim::TargetSpec& t : list) tubes.push_back(TubeJson(t));
    (*set)["targets.list"] = tubes;
  } else if (z.colors.enabled) {
    (*set)["targets.tube.color"] =
        Vec(Jitter(base.rig.world.targets.tube.color, z.colors.target_jitter, rng));
    if (!base.rig.world.targets.list.empty()) {
      json tubes = json::array();
      for (sim::TargetSpec t : base.rig.world.targets.list) {
        t.color = Jitter(t.color, z.colors.target_jitter, rng);
        tubes.push_back(TubeJson(t));
      }
      (*set)["targets.list"] = tubes;
    }
  }
}

// Distractor boxes beside and behind the belt, occluding posts in front of it (after the scene's
// own props): scenery.props.
void AddTubeProps(const bench::TubeBenchConfig& base, const UnitRig& u, Rng& rng, json* set) {
  const bench::DatasetRandomization& z = base.dataset.randomize;
  const sim::TubeBenchRigConfig& rig = base.rig;
  std::vector<sim::PropConfig> props = rig.scenery.props;
  if (z.distractors.enabled) {
    const int n = rng.I(z.distractors.min, z.distractors.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      p.size = Eigen::Vector3d(rng.U(0.1, 0.5), rng.U(0.1, 0.4), rng.U(0.1, 0.7));
      const double y_lo = 0.5 * rig.world.belt.width + 0.1 + 0.5 * p.size.y();
      const double y_hi = std::max(y_lo, rig.scenery.wall_y - 0.05 - 0.5 * p.size.y());
      p.position = Eigen::Vector3d(rng.U(-1.5, 1.5), rng.U(y_lo, y_hi), 0.5 * p.size.z());
      p.yaw_deg = rng.U(0.0, 90.0);
      p.color = RandomColor(rng, z.colors.background_value);
      props.push_back(p);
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
      const Eigen::Vector3d along = u.position + f * (u.look_at - u.position);
      const double half =
          f * std::abs(u.position.y()) * std::tan(0.5 * rig.camera.hfov_deg * kPi / 180.0);
      p.position = Eigen::Vector3d(along.x() + rng.U(-half, half), along.y(), 1.0);
      p.color = RandomColor(rng, Range{0.15, 0.55});
      props.push_back(p);
    }
  }
  if (props.size() != rig.scenery.props.size()) (*set)["scenery.props"] = PropsJson(props, false);
}

// The scene loader's options for a unit: the command's, then the draws, each as --set key=value.
bench::SceneLoadOptions UnitLoadOptions(const DatasetScene& scene, const json& set,
                                        std::uint64_t seed) {
  bench::SceneLoadOptions load;
  load.overrides = scene.overrides;
  for (const auto& [key, value] : set.items())
    load.overrides.push_back(key + "=" + YamlFlow(value));
  load.seed = seed;
  load.for_dataset = true;
  return load;
}

// A draw the scene refuses: the unit's seed, the key and why.
[[noreturn]] void RefuseDraw(const char* what, std::uint64_t seed, const InputError& e) {
  throw std::runtime_error(std::string("the randomised scene of ") + what + " " +
                           std::to_string(seed) + " is invalid at " + e.key() + ": " + e.message() +
                           " (narrow the dataset.randomize ranges)");
}

}  // namespace

bench::TubeBenchConfig RandomizeTube(const DatasetScene& scene, std::uint64_t unit_seed,
                                     json* used) {
  const bench::TubeBenchConfig& base = scene.tube;
  const bench::DatasetConfig& d = base.dataset;
  const bench::DatasetRandomization& z = d.randomize;
  const sim::CameraConfig& cam = base.rig.camera;
  Rng rng(StreamSeed(unit_seed, kRandomizeStream));
  json set = json::object(), drawn = json::object();
  const double fps = cam.fps / d.frame_stride;  // the unit's camera runs at the dataset rate
  set["camera.fps"] = fps;
  set["dataset.frame_stride"] = 1;
  double speed = base.rig.world.belt.speed;
  if (z.belt_speed.enabled) set["belt.speed"] = speed = rng.U(z.belt_speed.speed);
  if (z.sensor_noise.enabled) {
    set["camera.rgb_noise_std"] = rng.U(z.sensor_noise.rgb_std);
    set["camera.depth.subpixel"] = rng.U(z.sensor_noise.depth_subpixel);
    set["camera.exposure_ms"] =
        std::min({rng.U(z.sensor_noise.exposure_ms), 1000.0 / fps, 2000.0 * cam.first_frame_time});
    // The drawn exposure holds; the camera's auto exposure sets the gain (so a short exposure
    // is a noisy one, as on the sensor).
    if (cam.exposure_mode == sim::render::ExposureMode::kAuto) {
      set["camera.exposure_mode"] = "shutter_priority";
    }
  }
  Eigen::Vector3d position = cam.position, look_at = cam.look_at;
  if (z.camera_pose.enabled) {
    const double p = z.camera_pose.position, l = z.camera_pose.look_at;
    position += Eigen::Vector3d(rng.U(-p, p), rng.U(-p, p), rng.U(-p, p));
    look_at += Eigen::Vector3d(rng.U(-l, l), rng.U(-l, l), rng.U(-l, l));
    set["camera.position"] = Vec(position);
    set["camera.look_at"] = Vec(look_at);
  }
  if (z.lighting.enabled) {
    set["lighting"] =
        DrawLighting(z.lighting, (position - look_at).normalized(), rng, &drawn["lighting"]);
  }
  if (z.colors.enabled && z.colors.background) {
    set["belt.color"] = Vec(RandomColor(rng, z.colors.background_value));
    set["belt.frame_color"] = Vec(RandomColor(rng, z.colors.background_value));
    set["scenery.floor_color"] = Vec(RandomColor(rng, z.colors.background_value));
    set["scenery.wall_color"] = Vec(RandomColor(rng, z.colors.background_value));
  }
  if (z.textures.enabled) {
    set["belt.texture_tile"] =
        std::min(100.0, base.rig.world.belt.texture_tile * rng.U(z.textures.scale));
    // A procedural texture (or, a quarter of the time, the asset's own) per surface kind.
    set["belt.texture_variant"] = TextureVariant(rng, 0.75);
    set["targets.texture_variant"] = TextureVariant(rng, 0.75);
    set["scenery.texture_variant"] = TextureVariant(rng, 0.75);
  }
  const UnitRig unit{fps, speed, position, look_at};
  PlaceTubes(base, unit, rng, &set);
  AddTubeProps(base, unit, rng, &set);
  *used = {{"set", set}, {"drawn", drawn}};
  try {
    return bench::LoadSceneFromString(scene.text, scene.path, scene.base_dir,
                                      UnitLoadOptions(scene, set, unit_seed));
  } catch (const InputError& e) {
    RefuseDraw("unit seed", unit_seed, e);
  }
}

bench::LitchiBenchConfig RandomizeLitchi(const DatasetScene& scene, std::uint64_t view_seed,
                                         const Eigen::Vector3d& cluster_centre,
                                         std::vector<sim::ClusterSpec>* specs, json* used) {
  const bench::LitchiBenchConfig& base = scene.litchi_config;
  const sim::LitchiRigConfig& rig = base.rig;
  const bench::DatasetConfig& d = base.dataset;
  const bench::DatasetRandomization& z = d.randomize;
  Rng rng(StreamSeed(view_seed, kRandomizeStream));
  json set = json::object(), drawn = json::object();
  if (z.sensor_noise.enabled) {
    set["stereo.rgb_noise_std"] = rng.U(z.sensor_noise.rgb_std);
    set["rgbd.rgb_noise_std"] = rng.U(z.sensor_noise.rgb_std);
    set["rgbd.depth.subpixel"] = rng.U(z.sensor_noise.depth_subpixel);
  }
  Eigen::Vector3d stereo = rig.stereo.position, rgbd = rig.rgbd.position;
  if (z.camera_pose.enabled) {
    const double p = z.camera_pose.position;
    const Eigen::Vector3d shift(rng.U(-p, p), rng.U(-p, p), rng.U(-p, p));
    stereo += shift;
    rgbd += shift;
    set["stereo.position"] = Vec(stereo);
    set["rgbd.position"] = Vec(rgbd);
  }
  const Eigen::Vector3d cam = d.camera == bench::DatasetCamera::kRgbd ? rgbd
                              : d.camera == bench::DatasetCamera::kRight
                                  ? stereo + Eigen::Vector3d(rig.stereo.baseline, 0, 0)
                                  : stereo;
  if (z.lighting.enabled) {
    set["lighting"] =
        DrawLighting(z.lighting, (cam - cluster_centre).normalized(), rng, &drawn["lighting"]);
  }
  if (z.textures.enabled) {
    set["fruit_texture_variant"] = TextureVariant(rng, 0.5);
    set["background_texture_variant"] = TextureVariant(rng, 0.75);
  }
  if (z.colors.enabled) {
    // The fruits' colours are the clusters' (generated from the seed), not a scene key.
    json fruits = json::array();
    for (sim::ClusterSpec& spec : *specs) {
      for (sim::FruitSpec& f : spec.fruits) {
        f.color = Jitter(f.color, z.colors.target_jitter, rng);
        fruits.push_back(Vec(f.color));
      }
    }
    drawn["fruit_colors"] = fruits;
    if (z.colors.background) {
      set["background_color"] = Vec(RandomColor(rng, z.colors.background_value));
    }
  }
  std::vector<sim::PropConfig> props = rig.props;
  if (z.distractors.enabled) {
    const int n = rng.I(z.distractors.min, z.distractors.max);
    for (int i = 0; i < n; ++i) {
      sim::PropConfig p;
      p.size = Eigen::Vector3d(rng.U(0.05, 0.3), rng.U(0.05, 0.3), rng.U(0.05, 0.3));
      p.position =
          cluster_centre + Eigen::Vector3d(rng.U(-0.6, 0.6), rng.U(0.25, 0.85), rng.U(-0.6, 0.3));
      p.yaw_deg = rng.U(0.0, 90.0);
      p.color = RandomColor(rng, z.colors.background_value);
      props.push_back(p);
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
      props.push_back(p);
    }
  }
  if (props.size() != rig.props.size()) set["props"] = PropsJson(props, true);
  *used = {{"set", set}, {"drawn", drawn}};
  try {
    return bench::LoadLitchiSceneFromString(scene.text, scene.path, scene.base_dir,
                                            UnitLoadOptions(scene, set, view_seed));
  } catch (const InputError& e) {
    RefuseDraw("view seed", view_seed, e);
  }
}

}  // namespace silbench::experiments::dataset_detail
