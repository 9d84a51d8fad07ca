#include "silbench/experiments/dataset.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/sim_time.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/dataset_labels.h"
#include "silbench/experiments/loop/picking_truth.h"
#include "silbench/experiments/scene/scene_loader.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/experiments/sweep.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/physics/bench_world.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::uint64_t kUnitStream = 0x64736574;       // "dset"
constexpr std::uint64_t kRandomizeStream = 0x72616e64;  // "rand"
constexpr std::uint64_t kAugmentStream = 0x61756720;    // "aug "
constexpr std::uint64_t kSplitStream = 0x73706c74;      // "splt"
constexpr double kPi = 3.14159265358979323846;
const char* const kSplits[3] = {"train", "val", "test"};
const char* const kMotBenchmark = "SILBENCH";

struct Rng {
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  double U(const Range& r) { return r.max > r.min ? U(r.min, r.max) : r.min; }
  int I(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  bool P(double p) { return U(0.0, 1.0) < p; }
  std::mt19937_64 g;
};

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d RandomColor(Rng& rng, const Range& value) {
  return Eigen::Vector3d(rng.U(value), rng.U(value), rng.U(value));
}

Eigen::Vector3d Jitter(const Eigen::Vector3d& c, double j, Rng& rng) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = std::clamp(c[i] * (1.0 + rng.U(-j, j)), 0.0, 1.0);
  return out;
}

// Sunny, cloudy or back-lit; `towards_camera` is the direction from the targets to the camera.
sim::LightingConfig DrawLighting(const LightRandomization& z,
                                 const Eigen::Vector3d& towards_camera, Rng& rng, json* used) {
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
  return {{"asset", p.asset},     {"position", Vec(p.position)}, {"size", Vec(p.size)},
          {"yaw_deg", p.yaw_deg}, {"pitch_deg", p.pitch_deg},    {"color", Vec(p.color)}};
}

// Belt travel at time t of a smoothstep ramp to speed v over ramp_time T.
double Travel(double t, double v, double T) {
  if (T <= 0.0) return v * t;
  if (t >= T) return v * (0.5 * T + (t - T));
  const double u = t / T;
  return v * T * (u * u * u - 0.5 * u * u * u * u);
}

// One unit's scene on the tube bench: the randomisation of the sequence.
TubeBenchConfig RandomizeTube(const TubeBenchConfig& base, std::uint64_t unit_seed, json* used) {
  TubeBenchConfig c = base;
  c.seed = unit_seed;
  const DatasetConfig& d = base.dataset;
  const DatasetRandomization& z = d.randomize;
  Rng rng(StreamSeed(unit_seed, kRandomizeStream));
  c.rig.camera.fps = base.rig.camera.fps / d.frame_stride;  // the unit's camera runs at the dataset rate
  c.dataset.frame_stride = 1;
  json& u = *used;
  if (z.belt_speed.enabled) c.rig.world.belt.speed = rng.U(z.belt_speed.speed);
  u["belt_speed"] = c.rig.world.belt.speed;
  if (z.sensor_noise.enabled) {
    c.rig.camera.rgb_noise_std = rng.U(z.sensor_noise.rgb_std);
    c.rig.camera.depth.subpixel = rng.U(z.sensor_noise.depth_subpixel);
    c.rig.camera.exposure_ms = std::min({rng.U(z.sensor_noise.exposure_ms), 1000.0 / c.rig.camera.fps,
                                     2000.0 * c.rig.camera.first_frame_time});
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
    c.rig.lighting = DrawLighting(z.lighting, (c.rig.camera.position - c.rig.camera.look_at).normalized(), rng,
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
    c.rig.world.belt.texture_tile = std::min(100.0, c.rig.world.belt.texture_tile * rng.U(z.textures.scale));
    // A procedural texture (or, a quarter of the time, the asset's own) per surface kind.
    c.rig.world.belt.texture_variant = TextureVariant(rng, 0.75);
    c.rig.world.targets.texture_variant = TextureVariant(rng, 0.75);
    c.rig.scenery.texture_variant = TextureVariant(rng, 0.75);
  }
  u["textures"] = {{"belt_texture_tile", c.rig.world.belt.texture_tile},
                   {"belt_variant", c.rig.world.belt.texture_variant},
                   {"tube_variant", c.rig.world.targets.texture_variant},
                   {"box_variant", c.rig.scenery.texture_variant}};

  if (z.targets.enabled) {
    // Tubes that pass through the view while the sequence is recorded.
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
    c.rig.world.targets.tube.color = Jitter(c.rig.world.targets.tube.color, z.colors.target_jitter, rng);
    for (sim::TargetSpec& t : c.rig.world.targets.list)
      t.color = Jitter(t.color, z.colors.target_jitter, rng);
  }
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
      const Eigen::Vector3d along = c.rig.camera.position + f * (c.rig.camera.look_at - c.rig.camera.position);
      const double half =
          f * std::abs(c.rig.camera.position.y()) * std::tan(0.5 * c.rig.camera.hfov_deg * kPi / 180.0);
      p.position = Eigen::Vector3d(along.x() + rng.U(-half, half), along.y(), 1.0);
      p.color = RandomColor(rng, Range{0.15, 0.55});
      c.rig.scenery.props.push_back(p);
      props.push_back(PropJson(p));
    }
  }
  u["props"] = props;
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
                                       sim::ClusterSpec* spec, json* used) {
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
  const Eigen::Vector3d cam = d.camera == DatasetCamera::kRgbd ? c.rig.rgbd.position
                              : d.camera == DatasetCamera::kRight
                                  ? c.rig.stereo.position + Eigen::Vector3d(c.rig.stereo.baseline, 0, 0)
                                  : c.rig.stereo.position;
  if (z.lighting.enabled) {
    c.rig.lighting = DrawLighting(z.lighting, (cam - cluster_centre).normalized(), rng, &u["lighting"]);
  }
  if (z.textures.enabled) {
    c.rig.fruit_texture_variant = TextureVariant(rng, 0.5);
    c.rig.background_texture_variant = TextureVariant(rng, 0.75);
  }
  u["textures"] = {{"fruit_variant", c.rig.fruit_texture_variant},
                   {"background_variant", c.rig.background_texture_variant}};
  if (z.colors.enabled) {
    for (sim::FruitSpec& f : spec->fruits) f.color = Jitter(f.color, z.colors.target_jitter, rng);
    if (z.colors.background) c.rig.background_color = RandomColor(rng, z.colors.background_value);
    json fruits = json::array();
    for (const sim::FruitSpec& f : spec->fruits) fruits.push_back(Vec(f.color));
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
      p.asset = "leaf.gltf";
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

// What one render gives the label writers.
struct View {
  ImageRgb8 rgb;
  DepthImage depth;  // metres, 0 = invalid
  IdImage ids;
  CameraModel camera;
  std::vector<LabelObject> objects;
  json truth = json::array();  // per object: world facts, parallel to objects
  json info = json::object();  // time, randomisation
};

// The augmentation variants of one render: "" is the original.
std::vector<std::string> Variants(const DatasetAugmentation& a) {
  std::vector<std::string> v{""};
  if (a.mode != AugmentMode::kExpand) return v;
  if (a.motion_blur.enabled) v.push_back("blur");
  if (a.copy_cut.enabled) v.push_back("cut");
  if (a.brightness.enabled) v.push_back("bright");
  if (a.sharpen.enabled) v.push_back("sharp");
  return v;
}

struct Plan {
  bool litchi = false;
  int images = 0;
  int renders_per_unit = 0;
  std::vector<std::string> variants;
  int images_per_unit = 0;
  int units = 0;
  std::vector<int> unit_split;  // 0 train, 1 val, 2 test
  std::vector<std::string> class_names;
  int ImagesIn(int unit) const {
    return std::min(images_per_unit, images - unit * images_per_unit);
  }
};

std::string ImageName(int unit, int render, const std::string& variant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%05d_%03d%s%s", unit, render, variant.empty() ? "" : "_",
                variant.c_str());
  return buf;
}

std::string SequenceName(int unit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "seq%05d", unit);
  return buf;
}

Plan MakePlan(const DatasetScene& scene, const DatasetOptions& o) {
  const DatasetConfig& d = scene.dataset();
  Plan p;
  p.litchi = scene.litchi;
  p.images = o.images;
  p.renders_per_unit = p.litchi ? d.views_per_cluster : d.frames_per_sequence;
  p.variants = Variants(d.augment);
  p.images_per_unit = p.renders_per_unit * static_cast<int>(p.variants.size());
  p.units = (o.images + p.images_per_unit - 1) / p.images_per_unit;
  if (p.litchi) {
    p.class_names = {"fruit", "cluster"};
    if (d.stem_class) p.class_names.push_back("stem");
  } else {
    p.class_names = {d.class_name};
  }
  // Units per split: largest remainder, at least one for every share > 0 when there are enough.
  int count[3] = {0, 0, 0};
  double rest[3];
  int given = 0;
  for (int s = 0; s < 3; ++s) {
    const double want = o.split[static_cast<std::size_t>(s)] * p.units;
    count[s] = static_cast<int>(std::floor(want));
    rest[s] = want - count[s];
    given += count[s];
  }
  while (given < p.units) {
    const int s = static_cast<int>(std::max_element(rest, rest + 3) - rest);
    ++count[s];
    rest[s] = -1.0;
    ++given;
  }
  for (int s = 1; s < 3; ++s) {
    if (o.split[static_cast<std::size_t>(s)] > 0.0 && count[s] == 0 && count[0] > 1) {
      ++count[s];
      --count[0];
    }
  }
  if (count[0] == 0) {  // train always gets a unit
    const int s = count[1] >= count[2] ? 1 : 2;
    --count[s];
    ++count[0];
  }
  std::vector<int> order(static_cast<std::size_t>(p.units));
  for (int i = 0; i < p.units; ++i) order[static_cast<std::size_t>(i)] = i;
  std::uint64_t state = StreamSeed(scene.seed(), kSplitStream);
  for (int i = p.units - 1; i > 0; --i) {  // Fisher-Yates with a fixed generator
    state = Mix64(state + 0x9e3779b97f4a7c15ULL);
    const int j = static_cast<int>(state % static_cast<std::uint64_t>(i + 1));
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
  }
  p.unit_split.assign(static_cast<std::size_t>(p.units), 0);
  int k = 0;
  for (int s = 0; s < 3; ++s) {
    for (int n = 0; n < count[s]; ++n)
      p.unit_split[static_cast<std::size_t>(order[static_cast<std::size_t>(k++)])] = s;
  }
  return p;
}

// The files a worker wrote, with their SHA-256, relative to the dataset folder.
class UnitFiles {
 public:
  explicit UnitFiles(fs::path root) : root_(std::move(root)) {}
  std::string Full(const std::string& rel) const { return (root_ / rel).string(); }
  // Plain writes: the dataset appears by one rename of its staging folder once complete, after
  // one syncfs of the whole tree (an fsync per small file would cost more than the image).
  void Bytes(const std::string& rel, const std::string& text) {
    std::ofstream out(Full(rel), std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + Full(rel));
    files_[rel] = io::Sha256Hex(text);
  }
  // A second name for a file already written (MOTChallenge's img1/): a hard link when the file
  // system allows it, else a copy.
  void Link(const std::string& existing, const std::string& rel) {
    std::error_code ec;
    fs::create_hard_link(Full(existing), Full(rel), ec);
    if (ec) fs::copy_file(Full(existing), Full(rel));
    files_[rel] = files_.at(existing);
  }
  const std::map<std::string, std::string>& files() const { return files_; }

 private:
  fs::path root_;
  std::map<std::string, std::string> files_;
};

std::string YoloLine(const Label& l, int w, int h) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%d %.6f %.6f %.6f %.6f\n", l.object.class_id,
                0.5 * (l.x0 + l.x1) / w, 0.5 * (l.y0 + l.y1) / h,
                static_cast<double>(l.x1 - l.x0) / w, static_cast<double>(l.y1 - l.y0) / h);
  return buf;
}

json CameraJson(const CameraModel& cam) {
  const CameraIntrinsics& k = cam.intrinsics;
  json X = json::array();
  const Eigen::Matrix4d M = cam.X_WC.matrix();
  for (int r = 0; r < 4; ++r) X.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return {{"width", k.width}, {"height", k.height},
          {"fx", k.fx},       {"fy", k.fy},
          {"cx", k.cx},       {"cy", k.cy},
          {"X_WC", X},        {"axes", "OpenCV: x right, y down, z forward"}};
}

// Applies the augmentations chosen for this variant; returns what was done.
json Augment(const DatasetAugmentation& a, const std::string& variant, std::uint64_t seed,
             ImageRgb8* rgb, IdImage* mask) {
  Rng rng(seed);
  const bool expand = a.mode == AugmentMode::kExpand;
  auto chosen = [&](const char* name, bool enabled, double p) {
    // Every draw happens whether or not it is used, so one choice never shifts the others.
    const bool hit = rng.P(p);
    return expand ? variant == name : enabled && hit;
  };
  const bool cut = chosen("cut", a.copy_cut.enabled, a.copy_cut.probability);
  const bool blur = chosen("blur", a.motion_blur.enabled, a.motion_blur.probability);
  const bool bright = chosen("bright", a.brightness.enabled, a.brightness.probability);
  const bool sharp = chosen("sharp", a.sharpen.enabled, a.sharpen.probability);
  json done = json::array();
  if (cut) {
    std::vector<CutRect> rects;
    json list = json::array();
    for (int i = 0; i < a.copy_cut.count; ++i) {
      CutRect r;
      const int w = static_cast<int>(std::lround(rng.U(a.copy_cut.size) * rgb->width));
      const int h = static_cast<int>(std::lround(rng.U(a.copy_cut.size) * rgb->height));
      r.x0 = rng.I(0, std::max(0, rgb->width - w));
      r.y0 = rng.I(0, std::max(0, rgb->height - h));
      r.x1 = r.x0 + w;
      r.y1 = r.y0 + h;
      r.grey = static_cast<int>(std::lround(rng.U(a.copy_cut.grey)));
      rects.push_back(r);
      list.push_back({{"x", r.x0}, {"y", r.y0}, {"w", w}, {"h", h}, {"grey", r.grey}});
    }
    CopyCut(rgb, mask, rects);
    done.push_back({{"kind", "copy_cut"}, {"rects", list}});
  }
  if (blur) {
    const double len = rng.U(a.motion_blur.length_px), ang = rng.U(a.motion_blur.angle_deg);
    MotionBlur(rgb, len, ang);
    done.push_back({{"kind", "motion_blur"}, {"length_px", len}, {"angle_deg", ang}});
  }
  if (bright) {
    const double f = rng.U(a.brightness.factor);
    Brightness(rgb, f);
    done.push_back({{"kind", "brightness"}, {"factor", f}});
  }
  if (sharp) {
    const double s = rng.U(a.sharpen.strength);
    Sharpen(rgb, s);
    done.push_back({{"kind", "sharpen"}, {"strength", s}});
  }
  return done;
}

// Wall time of a worker's phases, for the log only.
double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct MotRow {
  int frame = 0;
  Label label;
};

// Writes one render's images (one per variant) and returns the MOT rows of its original.
void EmitRender(const DatasetScene& scene, const Plan& plan, int unit, int render, View& view,
                int images_left, UnitFiles* files, std::vector<MotRow>* mot, json* unit_meta) {
  const DatasetConfig& d = scene.dataset();
  const std::string split = kSplits[plan.unit_split[static_cast<std::size_t>(unit)]];
  const Image<std::uint16_t> depth_mm = io::DepthToMillimetres(view.depth);
  LabelPolicy policy;
  policy.min_visible_fraction = d.min_visible_fraction;
  policy.min_visible_pixels = d.min_visible_pixels;
  policy.flag_low_visibility = d.low_visibility == LowVisibility::kFlag;
  const int w = view.rgb.width, h = view.rgb.height;
  for (std::size_t v = 0; v < plan.variants.size() && static_cast<int>(v) < images_left; ++v) {
    const std::string& variant = plan.variants[v];
    const std::string name = ImageName(unit, render, variant);
    ImageRgb8 rgb = view.rgb;
    IdImage mask = view.ids;
    const std::uint64_t aug_seed =
        StreamSeed(StreamSeed(scene.seed(), kUnitStream, static_cast<std::uint64_t>(unit)),
                   kAugmentStream, static_cast<std::uint64_t>(render * 16) + v);
    const json augmentations = Augment(d.augment, variant, aug_seed, &rgb, &mask);
    const std::vector<Label> labels = MakeLabels(mask, view.objects, policy);

    const std::string image_rel = "images/" + split + "/" + name + ".png";
    files->Bytes(image_rel, io::EncodePngRgb8(rgb));
    const std::string mask_rel = "masks/" + split + "/" + name + ".png";
    files->Bytes(mask_rel, io::EncodePngGray16(mask));
    const std::string depth_rel = "depth/" + split + "/" + name + ".png";
    files->Bytes(depth_rel, io::EncodePngGray16(depth_mm));
    std::string yolo;
    json objects = json::array();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const Label& l = labels[i];
      if (l.Written()) yolo += YoloLine(l, w, h);
      json o = view.truth[i];
      o["class_id"] = l.object.class_id;
      o["class"] = plan.class_names[static_cast<std::size_t>(l.object.class_id)];
      o["instance_ids"] = l.object.ids;
      o["status"] = LabelStatusName(l.status);
      o["visible_pixels"] = l.pixels;
      o["visible_fraction"] = l.visible_fraction;
      o["full_area_px"] = l.object.full_area_px;
      if (l.pixels > 0) {
        o["bbox"] = {l.x0, l.y0, l.x1 - l.x0, l.y1 - l.y0};
        o["cut_by_border"] = l.cut_by_border;
      }
      if (l.Written()) {
        o["rle"] = {{"size", {h, w}}, {"counts", CompressRle(MaskRuns(mask, l))}};
      }
      objects.push_back(o);
    }
    files->Bytes("labels/" + split + "/" + name + ".txt", yolo);
    json meta = {{"image", image_rel},
                 {"mask", mask_rel},
                 {"depth", depth_rel},
                 {"split", split},
                 {"bench", plan.litchi ? "litchi" : "tube"},
                 {"unit", unit},
                 {"render", render},
                 {"variant", !variant.empty()        ? variant
                             : augmentations.empty() ? "original"
                                                     : "augmented"},
                 {"width", w},
                 {"height", h},
                 {"camera", CameraJson(view.camera)},
                 {"depth_units", "uint16 millimetres, 0 = invalid"},
                 {"mask_ids", plan.litchi ? "fruit i: 1 + i, stems 1000, leaves 2000+, branch "
                                            "3000, props 4000+, background 0"
                                          : "tube: its id, props 4000+, everything else 0"},
                 {"augmentations", augmentations},
                 {"objects", objects}};
    for (const auto& [k, val] : view.info.items()) meta[k] = val;
    files->Bytes("meta/" + name + ".json", meta.dump(1) + "\n");
    (*unit_meta)["images"].push_back({{"name", name}, {"split", split}});
    if (variant.empty() && mot) {
      for (const Label& l : labels) {
        if (l.pixels > 0 && l.object.track_id > 0) mot->push_back({render + 1, l});
      }
    }
  }
}

void WriteMotSequence(const Plan& plan, int unit, int frames, double fps, int w, int h,
                      const std::vector<MotRow>& rows, UnitFiles* files) {
  const std::string split = kSplits[plan.unit_split[static_cast<std::size_t>(unit)]];
  const std::string seq = SequenceName(unit);
  const std::string dir = std::string("mot/") + kMotBenchmark + "-" + split + "/" + seq;
  fs::create_directories(files->Full(dir + "/gt"));
  fs::create_directories(files->Full(dir + "/img1"));
  std::ostringstream ini;
  ini << "[Sequence]\nname=" << seq << "\nimDir=img1\nframeRate=" << fps << "\nseqLength=" << frames
      << "\nimWidth=" << w << "\nimHeight=" << h << "\nimExt=.png\n";
  files->Bytes(dir + "/seqinfo.ini", ini.str());
  // frame, id, bb_left, bb_top, bb_width, bb_height (1-based pixels, MOTChallenge), conf 1,
  // class (1: a labelled tube; 8, MOT's "distractor": visible but below the visibility
  // threshold, so evaluation neither rewards nor punishes tracking it), visibility.
  std::vector<MotRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(), [](const MotRow& a, const MotRow& b) {
    return a.label.object.track_id != b.label.object.track_id
               ? a.label.object.track_id < b.label.object.track_id
               : a.frame < b.frame;
  });
  std::string gt;
  char buf[160];
  for (const MotRow& r : sorted) {
    const Label& l = r.label;
    std::snprintf(buf, sizeof buf, "%d,%d,%d,%d,%d,%d,1,%d,%.4f\n", r.frame, l.object.track_id,
                  l.x0 + 1, l.y0 + 1, l.x1 - l.x0, l.y1 - l.y0,
                  l.status == LabelStatus::kKept ? 1 : 8, l.visible_fraction);
    gt += buf;
  }
  files->Bytes(dir + "/gt/gt.txt", gt);
  for (int f = 0; f < frames; ++f) {
    char img[32];
    std::snprintf(img, sizeof img, "/img1/%06d.png", f + 1);
    files->Link("images/" + split + "/" + ImageName(unit, f, "") + ".png", dir + img);
  }
}

// A worker's renderers, kept from unit to unit.
struct WorkerRenderers {
  std::unique_ptr<sim::render::Renderer> tube, stereo, rgbd;
};

void RunTubeUnit(const DatasetScene& scene, const Plan& plan, int unit, std::uint64_t unit_seed,
                 UnitFiles* files, json* unit_meta, WorkerRenderers* renderers) {
  auto t0 = std::chrono::steady_clock::now();
  json used;
  const TubeBenchConfig c = RandomizeTube(scene.tube, unit_seed, &used);
  if (!renderers->tube) {
    renderers->tube = std::make_unique<sim::render::Renderer>(c.rig.camera.width, c.rig.camera.height);
  }
  sim::TubeBenchRig rig(c.rig, c.seed, renderers->tube.get());
  double setup_s = Since(t0), render_s = 0.0, write_s = 0.0;
  (*unit_meta)["renderer"] = rig.RendererDescription();
  const int images = plan.ImagesIn(unit);
  const int per_render = static_cast<int>(plan.variants.size());
  const int renders = (images + per_render - 1) / per_render;
  std::vector<MotRow> mot;
  int w = 0, h = 0;
  for (int r = 0; r < renders; ++r) {
    t0 = std::chrono::steady_clock::now();
    sim::RigFrame f = rig.NextFrame();
    render_s += Since(t0);
    View v;
    v.rgb = std::move(f.sensor.rgb);
    v.depth = std::move(f.sensor.depth);
    v.ids = std::move(f.truth.ids);
    v.camera = f.sensor.camera;
    for (const sim::ObjectTruth& o : f.truth.objects) {
      LabelObject obj;
      obj.class_id = 0;
      obj.track_id = o.id;
      obj.ids = {static_cast<std::uint16_t>(o.id)};
      obj.full_area_px = o.silhouette_area_px;
      v.objects.push_back(obj);
      v.truth.push_back(
          {{"tube_id", o.id},
           {"diameter_m", o.diameter},
           {"center_W", Vec(o.center_W)},
           {"projected_box", {o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]}}});
    }
    v.info = {{"time_s", SimTimeToSeconds(f.sensor.t_capture)},
              {"sequence", SequenceName(unit)},
              {"frame", r + 1},
              {"belt_speed_mps", f.truth.belt_speed},
              {"randomization", used}};
    w = v.rgb.width;
    h = v.rgb.height;
    t0 = std::chrono::steady_clock::now();
    EmitRender(scene, plan, unit, r, v, images - r * per_render, files, &mot, unit_meta);
    write_s += Since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  WriteMotSequence(plan, unit, renders, c.rig.camera.fps, w, h, mot, files);
  write_s += Since(t0);
  (*unit_meta)["timing"] = {{"setup_s", setup_s}, {"render_s", render_s}, {"write_s", write_s}};
}

void RunLitchiUnit(const DatasetScene& scene, const Plan& plan, int unit, std::uint64_t unit_seed,
                   UnitFiles* files, json* unit_meta, WorkerRenderers* renderers) {
  auto t0 = std::chrono::steady_clock::now();
  double setup_s = 0.0, render_s = 0.0, write_s = 0.0;
  LitchiBenchConfig base = scene.litchi_config;
  base.seed = unit_seed;
  const sim::ClusterSpec spec = sim::GenerateCluster(base.world.cluster, unit_seed);
  sim::ClusterWorld world(base.world, spec, unit_seed);
  const sim::SettleResult settle = world.Settle();
  const sim::ClusterSnapshot pose = world.Snapshot();
  const sim::ClusterTruth truth = world.Truth();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : truth.fruit_centres) centre += p;
  centre /= std::max<std::size_t>(1, truth.fruit_centres.size());
  const DatasetConfig& d = base.dataset;
  const int images = plan.ImagesIn(unit);
  const int per_render = static_cast<int>(plan.variants.size());
  const int renders = (images + per_render - 1) / per_render;
  setup_s += Since(t0);  // generating and settling the cluster
  for (int r = 0; r < renders; ++r) {
    t0 = std::chrono::steady_clock::now();
    const std::uint64_t view_seed =
        StreamSeed(unit_seed, kRandomizeStream, static_cast<std::uint64_t>(r));
    json used;
    sim::ClusterSpec look = spec;
    LitchiBenchConfig c = RandomizeLitchi(base, view_seed, centre, &look, &used);
    c.seed = view_seed;
    if (!renderers->stereo) {
      renderers->stereo = std::make_unique<sim::render::Renderer>(c.rig.stereo.width, c.rig.stereo.height);
      renderers->rgbd = std::make_unique<sim::render::Renderer>(c.rig.rgbd.width, c.rig.rgbd.height);
    }
    sim::LitchiRig rig(c.rig, c.seed, renderers->stereo.get(), renderers->rgbd.get());
    (*unit_meta)["renderer"] = rig.RendererDescription();
    View v;
    sim::ClusterViewTruth vt;
    if (d.camera == DatasetCamera::kRgbd) {
      sim::RgbdFrame f = rig.RenderRgbd(look, pose, truth, view_seed);
      v.rgb = std::move(f.rgb);
      v.depth = std::move(f.depth);
      v.camera = f.camera;
      vt = std::move(f.truth);
    } else {
      sim::StereoFrame f = rig.RenderStereo(look, pose, truth, view_seed);
      const bool left = d.camera == DatasetCamera::kLeft;
      v.rgb = std::move(left ? f.left : f.right);
      v.camera = left ? f.left_camera : f.right_camera;
      vt = std::move(left ? f.left_truth : f.right_truth);
      v.depth = vt.depth;  // the stereo views carry true depth
    }
    v.ids = std::move(vt.ids);
    LabelObject cluster;
    cluster.class_id = 1;
    for (const sim::FruitView& fv : vt.fruits) {
      LabelObject fruit;
      fruit.class_id = 0;
      fruit.track_id = 1 + fv.fruit;
      fruit.ids = {static_cast<std::uint16_t>(1 + fv.fruit)};
      fruit.full_area_px = fv.projected_area_px;
      cluster.ids.push_back(fruit.ids[0]);
      cluster.full_area_px += fv.projected_area_px;
      v.objects.push_back(fruit);
      v.truth.push_back({{"fruit", fv.fruit},
                         {"center_W", Vec(truth.fruit_centres[static_cast<std::size_t>(fv.fruit)])},
                         {"diameter_m", spec.fruits[static_cast<std::size_t>(fv.fruit)].diameter}});
    }
    v.objects.push_back(cluster);
    v.truth.push_back({{"picking_point_W", Vec(truth.picking_point_W)},
                       {"picking_px", {vt.picking_px.x(), vt.picking_px.y()}},
                       {"picking_in_image", vt.picking_in_image},
                       {"scene_type", std::string(1, MidlineTruthOf(vt, c).type)}});
    if (d.stem_class) {
      LabelObject stem;
      stem.class_id = 2;
      stem.ids = {sim::kStemInstanceId};
      v.objects.push_back(stem);
      v.truth.push_back(json::object());
    }
    render_s += Since(t0);  // the rig's set-up included
    t0 = std::chrono::steady_clock::now();
    v.info = {{"cluster", unit},
              {"view", r},
              {"camera_name", DatasetCameraName(d.camera)},
              {"settled", settle.settled},
              {"settle_time_s", SimTimeToSeconds(settle.time)},
              {"randomization", used}};
    EmitRender(scene, plan, unit, r, v, images - r * per_render, files, nullptr, unit_meta);
    write_s += Since(t0);
  }
  (*unit_meta)["timing"] = {{"setup_s", setup_s}, {"render_s", render_s}, {"write_s", write_s}};
}

struct SharedCounters {
  std::atomic<std::int64_t> images{0};
  std::atomic<int> next_unit{0};
  std::atomic<int> stop{0};
};

std::string WorkFile(int unit) {
  char buf[48];
  std::snprintf(buf, sizeof buf, ".work/unit_%05d.json", unit);
  return buf;
}

void RunUnit(const DatasetScene& scene, const Plan& plan, int unit, const fs::path& root,
             SharedCounters* counters, WorkerRenderers* renderers) {
  const std::uint64_t unit_seed =
      StreamSeed(scene.seed(), kUnitStream, static_cast<std::uint64_t>(unit));
  UnitFiles files(root);
  json meta = {{"unit", unit}, {"images", json::array()}};
  if (plan.litchi) {
    RunLitchiUnit(scene, plan, unit, unit_seed, &files, &meta, renderers);
  } else {
    RunTubeUnit(scene, plan, unit, unit_seed, &files, &meta, renderers);
  }
  meta["files"] = files.files();
  counters->images += static_cast<std::int64_t>(meta["images"].size());
  io::WriteFileAtomic((root / WorkFile(unit)).string(), meta.dump());
}

// COCO for one split, from the meta files its units wrote.
json Coco(const Plan& plan, const fs::path& root, int split, const std::vector<json>& units,
          int* image_id, int* annotation_id) {
  json coco;
  coco["info"] = {{"description", "SILBench synthetic dataset"}, {"version", SilbenchVersion()}};
  coco["licenses"] = json::array();
  json cats = json::array();
  for (std::size_t i = 0; i < plan.class_names.size(); ++i) {
    cats.push_back({{"id", i + 1}, {"name", plan.class_names[i]}, {"supercategory", "object"}});
  }
  coco["categories"] = cats;
  coco["images"] = json::array();
  coco["annotations"] = json::array();
  for (const json& u : units) {
    for (const json& im : u["images"]) {
      if (im["split"] != kSplits[split]) continue;
      const json meta = json::parse(
          io::ReadFile((root / "meta" / (im["name"].get<std::string>() + ".json")).string()));
      const int id = ++*image_id;
      coco["images"].push_back({{"id", id},
                                {"file_name", im["name"].get<std::string>() + ".png"},
                                {"width", meta["width"]},
                                {"height", meta["height"]}});
      for (const json& o : meta["objects"]) {
        if (!o.contains("rle")) continue;
        const json& b = o["bbox"];
        coco["annotations"].push_back({{"id", ++*annotation_id},
                                       {"image_id", id},
                                       {"category_id", o["class_id"].get<int>() + 1},
                                       {"bbox", b},
                                       {"area", o["visible_pixels"]},
                                       {"segmentation", o["rle"]},
                                       {"iscrowd", o["status"] == "flagged" ? 1 : 0},
                                       {"visible_fraction", o["visible_fraction"]},
                                       {"flagged", o["status"] == "flagged"}});
      }
    }
  }
  return coco;
}

// Flushes the file system holding `dir` (one syncfs instead of an fsync per file).
void SyncTree(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::syncfs(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot sync " + dir.string());
  }
  ::close(fd);
}

std::string SplitText(const std::vector<double>& split) {
  std::ostringstream os;
  os << split[0] << "," << split[1] << "," << split[2];
  return os.str();
}

}  // namespace

DatasetScene LoadDatasetScene(const std::string& path, const std::vector<std::string>& overrides,
                              std::optional<std::uint64_t> seed) {
  DatasetScene s;
  s.path = path;
  s.overrides = overrides;
  SceneLoadOptions load;
  load.overrides = overrides;
  load.seed = seed;
  s.litchi = SceneBench(path) == Bench::kLitchi;
  if (s.litchi) {
    s.litchi_config = LoadLitchiScene(path, load);
  } else {
    s.tube = LoadScene(path, load);
  }
  return s;
}

std::vector<double> ParseSplit(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  const auto bad = [&](const std::string& why) {
    return InputError("--split", "--split", 0,
                      "expected train,val,test fractions summing to 1 (e.g. 0.8,0.1,0.1), " + why +
                          ": '" + text + "'");
  };
  while (std::getline(ss, part, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument("junk");
      if (!std::isfinite(x) || x < 0.0 || x > 1.0) throw bad("each in [0, 1]");
      v.push_back(x);
    } catch (const std::logic_error&) {
      throw bad("not a number");
    }
  }
  if (v.size() != 3) throw bad("three values");
  if (std::abs(v[0] + v[1] + v[2] - 1.0) > 1e-6) throw bad("they must sum to 1");
  if (!(v[0] > 0.0)) throw bad("the train share must be > 0");
  return v;
}

DatasetOutcome RunDataset(const DatasetScene& scene, const DatasetOptions& o, std::ostream& log) {
  if (o.images < 1 || o.images > 1000000) {
    throw InputError("--images", "--images", 0,
                     "must be in [1, 1000000], got " + std::to_string(o.images));
  }
  if (o.jobs < 0 || o.jobs > 256) {
    throw InputError("--jobs", "--jobs", 0,
                     "must be in [1, 256] (0: one per core), got " + std::to_string(o.jobs));
  }
  if (o.split.size() != 3) throw InputError("--split", "--split", 0, "expected three fractions");
  const Plan plan = MakePlan(scene, o);
  const int jobs = std::min(o.jobs == 0 ? AvailableCores() : o.jobs, plan.units);
  io::StagedOutputDir out(o.out_dir);
  const fs::path root = out.Path("");
  fs::create_directories(root / ".work");
  fs::create_directories(root / "meta");
  fs::create_directories(root / "annotations");
  for (int s = 0; s < 3; ++s) {
    if (o.split[static_cast<std::size_t>(s)] <= 0.0) continue;
    for (const char* kind : {"images", "labels", "masks", "depth"}) {
      fs::create_directories(root / kind / kSplits[s]);
    }
  }
  log << "dataset: " << o.images << " images of the " << (plan.litchi ? "litchi" : "tube")
      << " bench in " << plan.units << (plan.litchi ? " cluster" : " sequence")
      << (plan.units == 1 ? "" : "s") << " of up to " << plan.images_per_unit << " ("
      << plan.variants.size() << " per render), split " << SplitText(o.split) << ", " << jobs
      << " worker(s)\n";
  log.flush();

  ::setenv("LP_NUM_THREADS", "0", 0);
  void* mem = ::mmap(nullptr, sizeof(SharedCounters), PROT_READ | PROT_WRITE,
                     MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) throw std::runtime_error("mmap of the shared counters failed");
  auto* counters = new (mem) SharedCounters();
  const auto wall0 = std::chrono::steady_clock::now();
  // `jobs` long-lived workers take units in turn from a shared counter; each keeps its GL
  // contexts from unit to unit (a unit's bytes depend only on its seed, so which worker took it
  // does not matter).
  std::map<pid_t, int> running;  // worker pid -> worker number
  const pid_t parent = ::getpid();
  auto last = wall0;
  std::string failure;
  for (int w = 0; w < jobs; ++w) {
    std::fflush(nullptr);
    log.flush();
    const pid_t pid = ::fork();
    if (pid < 0) {
      counters->stop = 1;  // the workers already started finish their unit and stop
      failure = "fork failed";
      break;
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(3);
      cv::setNumThreads(1);
      WorkerRenderers renderers;
      int rc = 0;
      while (counters->stop.load() == 0) {
        const int unit = counters->next_unit.fetch_add(1);
        if (unit >= plan.units) break;
        try {
          RunUnit(scene, plan, unit, root, counters, &renderers);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "\nunit %d failed: %s\n", unit, e.what());
          counters->stop = 1;
          rc = 1;
        }
      }
      ::_exit(rc);
    }
    running[pid] = w;
  }
  while (!running.empty()) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      auto it = running.find(pid);
      if (it == running.end()) continue;
      running.erase(it);
      if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) && failure.empty()) {
        counters->stop = 1;
        failure = "a worker failed (" + DescribeExit(status) + ")";
      }
      continue;
    }
    if (pid < 0 && errno != EINTR) throw std::runtime_error("waitpid failed");
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last >= std::chrono::seconds(1)) {
      last = now;
      const double wall = std::chrono::duration<double>(now - wall0).count();
      const double done = static_cast<double>(counters->images.load());
      const double rate = done / std::max(wall, 1e-9);
      std::fprintf(stderr, "\rdataset: %.0f/%d images, %.1f images/s", done, o.images, rate);
      if (rate > 0.0) std::fprintf(stderr, ", about %.0f s left   ", (o.images - done) / rate);
      std::fflush(stderr);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (o.progress) std::fprintf(stderr, "\n");
  counters->~SharedCounters();
  ::munmap(mem, sizeof(SharedCounters));
  for (int u = 0; u < plan.units && failure.empty(); ++u) {
    if (!fs::exists(root / WorkFile(u))) failure = "unit " + std::to_string(u) + " is missing";
  }
  const bool failed = !failure.empty();
  if (failed) throw std::runtime_error(failure + "; nothing was written to " + o.out_dir);

  // Gather the units in order: file hashes, image lists.
  std::vector<json> units;
  std::map<std::string, std::string> files;
  std::string renderer;
  double phase[3] = {0.0, 0.0, 0.0};
  for (int u = 0; u < plan.units; ++u) {
    units.push_back(json::parse(io::ReadFile((root / WorkFile(u)).string())));
    const json& t = units.back()["timing"];
    phase[0] += t.value("setup_s", 0.0);
    phase[1] += t.value("render_s", 0.0);
    phase[2] += t.value("write_s", 0.0);
    for (const auto& [k, v] : units.back()["files"].items()) files[k] = v.get<std::string>();
    if (renderer.empty()) renderer = units.back().value("renderer", "");
  }
  fs::remove_all(root / ".work");
  const double busy = std::max(1e-9, phase[0] + phase[1] + phase[2]);
  char line[200];
  std::snprintf(line, sizeof line,
                "dataset: worker time %.1f s: scene set-up %.0f%% (%s), simulate + render %.0f%%, "
                "labels + files %.0f%%\n",
                busy, 100 * phase[0] / busy,
                plan.litchi ? "cluster generation and settling" : "rig, GL context, belt start-up",
                100 * phase[1] / busy, 100 * phase[2] / busy);
  log << line;
  UnitFiles top(root);
  int image_id = 0, annotation_id = 0;
  int counts[3] = {0, 0, 0};
  for (const json& u : units) {
    for (const json& im : u["images"]) {
      for (int s = 0; s < 3; ++s) counts[s] += im["split"] == kSplits[s];
    }
  }
  for (int s = 0; s < 3; ++s) {
    if (o.split[static_cast<std::size_t>(s)] <= 0.0) continue;
    const json coco = Coco(plan, root, s, units, &image_id, &annotation_id);
    top.Bytes(std::string("annotations/instances_") + kSplits[s] + ".json", coco.dump() + "\n");
  }
  std::ostringstream yaml;
  yaml << "# Ultralytics YOLO dataset written by silbench " << SilbenchVersion()
       << ". Paths are relative to this file's folder (no 'path' key).\n";
  yaml << "train: images/train\n";
  // Ultralytics needs a val set: without val images it validates on train (said here).
  if (counts[1] > 0) {
    yaml << "val: images/val\n";
  } else {
    yaml << "val: images/train  # this dataset has no val images (--split)\n";
  }
  if (counts[2] > 0) yaml << "test: images/test\n";
  yaml << "nc: " << plan.class_names.size() << "\nnames:\n";
  for (std::size_t i = 0; i < plan.class_names.size(); ++i)
    yaml << "  " << i << ": " << json(plan.class_names[i]).dump() << "\n";
  top.Bytes("data.yaml", yaml.str());
  if (!plan.litchi) {
    fs::create_directories(root / "mot" / "seqmaps");
    for (int s = 0; s < 3; ++s) {
      std::string map = "name\n";
      for (int u = 0; u < plan.units; ++u) {
        if (plan.unit_split[static_cast<std::size_t>(u)] == s) map += SequenceName(u) + "\n";
      }
      if (map == "name\n") continue;
      top.Bytes(std::string("mot/seqmaps/") + kMotBenchmark + "-" + kSplits[s] + ".txt", map);
    }
  }
  for (const auto& [k, v] : top.files()) files[k] = v;

  // The command that reproduces these bytes (no --out or --jobs: they do not change them).
  std::ostringstream cmd;
  cmd << "silbench dataset " << scene.path << " --images " << o.images << " --split "
      << SplitText(o.split) << " --seed " << scene.seed();
  for (const std::string& s : scene.overrides) cmd << " --set " << s;
  json manifest = {
      {"command", cmd.str()},
      {"scene", scene.path},
      {"scene_sha256", io::Sha256Hex(io::ReadFile(scene.path))},
      {"bench", plan.litchi ? "litchi" : "tube"},
      {"seed", scene.seed()},
      {"images", o.images},
      {"images_per_split", {{"train", counts[0]}, {"val", counts[1]}, {"test", counts[2]}}},
      {"units", plan.units},
      {"classes", plan.class_names},
      {"silbench_version", SilbenchVersion()},
      {"git_commit", BuildGitCommit()},
      {"versions",
       {{"bullet", sim::PhysicsEngineVersion()},
        {"opencv", OpenCvVersion()},
        {"renderer", renderer}}},
      {"files", files}};
  out.WriteText("manifest.json", manifest.dump(1) + "\n");
  const auto sync0 = std::chrono::steady_clock::now();
  SyncTree(root);  // every file on disk before the folder appears
  log << "dataset: flushed to disk in "
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - sync0).count() << " s\n";
  out.Commit();
  io::FsyncDir(fs::absolute(fs::path(o.out_dir)).lexically_normal().parent_path().string());

  DatasetOutcome outcome;
  outcome.images = counts[0] + counts[1] + counts[2];
  outcome.units = plan.units;
  outcome.labels = annotation_id;
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return outcome;
}

int VerifyDataset(const std::string& dir, std::ostream& out) {
  const fs::path root(dir);
  json manifest;
  try {
    manifest = json::parse(io::ReadFile((root / "manifest.json").string()));
  } catch (const std::exception& e) {
    throw InputError(dir, "manifest.json", 0, std::string("no readable manifest: ") + e.what());
  }
  if (!manifest.contains("files") || !manifest["files"].is_object()) {
    throw InputError((root / "manifest.json").string(), "files", 0, "missing the file list");
  }
  int bad = 0;
  std::map<std::string, bool> listed;
  for (const auto& [rel, sha] : manifest["files"].items()) {
    listed[rel] = true;
    const fs::path p = root / rel;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      out << "missing: " << rel << "\n";
      ++bad;
      continue;
    }
    if (io::Sha256Hex(io::ReadFile(p.string())) != sha.get<std::string>()) {
      out << "modified: " << rel << "\n";
      ++bad;
    }
  }
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).generic_string();
    if (rel == "manifest.json" || listed.count(rel)) continue;
    out << "unexpected: " << rel << "\n";
    ++bad;
  }
  return bad;
}

}  // namespace silbench::experiments
