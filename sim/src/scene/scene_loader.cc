#include "silbench/sim/scene/scene_loader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/sim/scene/litchi_config.h"

namespace silbench::sim {
namespace {

namespace fs = std::filesystem;

// Reads YAML maps into config structs, remembering the line of every key and complaining about
// keys nobody asked for.
class SceneReader {
 public:
  SceneReader(std::string file, std::map<std::string, std::string> overrides)
      : file_(std::move(file)), overrides_(std::move(overrides)) {}

  [[noreturn]] void Fail(const std::string& key, int line, const std::string& msg) const {
    // A key an override gave, a section an override created on the way to its key, or a part
    // of an override's value ("a.range.min" of --set a.range=[1, 0]).
    for (const auto& [k, v] : overrides_) {
      if (k == key || k.rfind(key + ".", 0) == 0 || key.rfind(k + ".", 0) == 0 ||
          key.rfind(k + "[", 0) == 0)
        throw InputError("--set " + k + "=" + v, key, 0, msg);
    }
    throw InputError(file_, key, line, msg);
  }

  static int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

  // Checks that `map` (at `path`) is a map whose keys are all in `allowed`.
  void ExpectMap(const YAML::Node& map, const std::string& path,
                 std::initializer_list<const char*> allowed) {
    if (!map.IsMap()) Fail(path, LineOf(map), "expected a map of keys");
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = path.empty() ? key : path + "." + key;
      if (!ok.count(key)) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        Fail(full, LineOf(kv.first), "unknown key; allowed here: " + list);
      }
      lines_[full] = LineOf(kv.first);
    }
  }

  void ExpectMapKeys(const YAML::Node& map, const std::string& path,
                     const std::vector<std::string>& allowed) {
    if (!map.IsMap()) Fail(path, LineOf(map), "expected a map of keys");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = path.empty() ? key : path + "." + key;
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(full, LineOf(kv.first), "unknown key; allowed here: " + list);
      }
      lines_[full] = LineOf(kv.first);
    }
  }

  // A [min, max] pair.
  void RangeOf(const YAML::Node& map, const std::string& path, const char* key, Range* out) {
    const YAML::Node n = map[key];
    if (!n) return;
    const std::string full = Join(path, key);
    if (!n.IsSequence() || n.size() != 2) Fail(full, LineOf(n), "expected [min, max]");
    try {
      out->min = n[0].as<double>();
      out->max = n[1].as<double>();
    } catch (const YAML::Exception&) {
      Fail(full, LineOf(n), "expected [min, max], two numbers");
    }
  }

  template <typename T>
  void Scalar(const YAML::Node& map, const std::string& path, const char* key, T* out,
              const char* what) {
    const YAML::Node n = map[key];
    if (!n) return;
    const std::string full = Join(path, key);
    if (!n.IsScalar()) Fail(full, LineOf(n), std::string("expected ") + what);
    try {
      *out = n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(full, LineOf(n), std::string("expected ") + what + ", got '" + n.Scalar() + "'");
    }
  }
  void Number(const YAML::Node& m, const std::string& p, const char* k, double* out) {
    Scalar(m, p, k, out, "a number");
  }
  void Integer(const YAML::Node& m, const std::string& p, const char* k, int* out) {
    Scalar(m, p, k, out, "an integer");
  }
  void Bool(const YAML::Node& m, const std::string& p, const char* k, bool* out) {
    Scalar(m, p, k, out, "true or false");
  }
  void String(const YAML::Node& m, const std::string& p, const char* k, std::string* out) {
    Scalar(m, p, k, out, "a string");
  }
  void Vector3(const YAML::Node& map, const std::string& path, const char* key,
               Eigen::Vector3d* out) {
    const YAML::Node n = map[key];
    if (!n) return;
    const std::string full = Join(path, key);
    if (!n.IsSequence() || n.size() != 3) Fail(full, LineOf(n), "expected a list of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      try {
        (*out)[i] = n[i].as<double>();
      } catch (const YAML::Exception&) {
        Fail(full, LineOf(n[i]), "expected a list of 3 numbers");
      }
    }
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  // Line of a key reported by Validate(); falls back to its parents ("a.b[2].c" → "a.b[2]" → ...).
  int LineFor(std::string key) const {
    while (!key.empty()) {
      auto it = lines_.find(key);
      if (it != lines_.end()) return it->second;
      const auto cut = key.find_last_of(".[");
      if (cut == std::string::npos) break;
      key = key.substr(0, cut);
    }
    return 0;
  }
  void NoteLine(const std::string& key, int line) { lines_[key] = line; }

 private:
  std::string file_;
  std::map<std::string, std::string> overrides_;
  std::map<std::string, int> lines_;
};

void ReadTube(SceneReader& r, const YAML::Node& n, const std::string& path, TargetSpec* t,
              bool with_x) {
  if (with_x) {
    r.ExpectMap(n, path, {"x", "y", "diameter", "height", "mass", "color"});
    r.Number(n, path, "x", &t->x);
  } else {
    r.ExpectMap(n, path, {"y", "diameter", "height", "mass", "color"});
  }
  r.Number(n, path, "y", &t->y);
  r.Number(n, path, "diameter", &t->diameter);
  r.Number(n, path, "height", &t->height);
  r.Number(n, path, "mass", &t->mass);
  r.Vector3(n, path, "color", &t->color);
}

void ReadLighting(SceneReader& r, const YAML::Node& n, LightingConfig* l) {
  r.ExpectMap(n, "lighting", {"sun_direction", "sun_color", "ambient"});
  r.Vector3(n, "lighting", "sun_direction", &l->sun_direction);
  r.Vector3(n, "lighting", "sun_color", &l->sun_color);
  r.Vector3(n, "lighting", "ambient", &l->ambient);
}

void ReadDepth(SceneReader& r, const YAML::Node& n, const std::string& p, DepthNoiseConfig* d) {
  r.ExpectMap(n, p,
              {"noise", "baseline", "hfov_deg", "subpixel", "quantization", "min_range",
               "max_range", "edge_jump"});
  r.Bool(n, p, "noise", &d->enabled);
  r.Number(n, p, "baseline", &d->baseline);
  r.Number(n, p, "hfov_deg", &d->hfov_deg);
  r.Number(n, p, "subpixel", &d->subpixel);
  r.Number(n, p, "quantization", &d->quantization);
  r.Number(n, p, "min_range", &d->min_range);
  r.Number(n, p, "max_range", &d->max_range);
  r.Number(n, p, "edge_jump", &d->edge_jump);
}

void ReadPerception(SceneReader& r, const YAML::Node& n, PerceptionSettings* p) {
  r.ExpectMap(n, "perception", {"detector", "tracker", "trigger", "device", "calibration"});
  if (const YAML::Node d = n["detector"]) {
    const std::string k = "perception.detector";
    r.ExpectMap(d, k,
                {"hue_min", "hue_max", "sat_min", "sat_max", "val_min", "val_max", "open_px",
                 "close_px", "min_area_px", "max_area_fraction", "min_aspect", "max_aspect",
                 "min_score", "depth_gating", "min_depth", "max_depth"});
    DetectorSettings& s = p->detector;
    r.Number(d, k, "hue_min", &s.hue_min);
    r.Number(d, k, "hue_max", &s.hue_max);
    r.Number(d, k, "sat_min", &s.sat_min);
    r.Number(d, k, "sat_max", &s.sat_max);
    r.Number(d, k, "val_min", &s.val_min);
    r.Number(d, k, "val_max", &s.val_max);
    r.Integer(d, k, "open_px", &s.open_px);
    r.Integer(d, k, "close_px", &s.close_px);
    r.Number(d, k, "min_area_px", &s.min_area_px);
    r.Number(d, k, "max_area_fraction", &s.max_area_fraction);
    r.Number(d, k, "min_aspect", &s.min_aspect);
    r.Number(d, k, "max_aspect", &s.max_aspect);
    r.Number(d, k, "min_score", &s.min_score);
    r.Bool(d, k, "depth_gating", &s.depth_gating);
    r.Number(d, k, "min_depth", &s.min_depth);
    r.Number(d, k, "max_depth", &s.max_depth);
  }
  if (const YAML::Node t = n["tracker"]) {
    const std::string k = "perception.tracker";
    r.ExpectMap(t, k,
                {"track_thresh", "low_thresh", "new_track_thresh", "match_thresh",
                 "second_match_thresh", "unconfirmed_match_thresh", "track_buffer", "fuse_score"});
    TrackerSettings& s = p->tracker;
    r.Number(t, k, "track_thresh", &s.track_thresh);
    r.Number(t, k, "low_thresh", &s.low_thresh);
    r.Number(t, k, "new_track_thresh", &s.new_track_thresh);
    r.Number(t, k, "match_thresh", &s.match_thresh);
    r.Number(t, k, "second_match_thresh", &s.second_match_thresh);
    r.Number(t, k, "unconfirmed_match_thresh", &s.unconfirmed_match_thresh);
    r.Integer(t, k, "track_buffer", &s.track_buffer);
    r.Bool(t, k, "fuse_score", &s.fuse_score);
  }
  if (const YAML::Node g = n["trigger"]) {
    const std::string k = "perception.trigger";
    r.ExpectMap(g, k, {"line", "box"});
    r.String(g, k, "box", &p->trigger.box);
    if (const YAML::Node line = g["line"]) {
      const int at = SceneReader::LineOf(line);
      if (!line.IsSequence()) r.Fail(k + ".line", at, "expected [ax, ay, bx, by] in pixels");
      p->trigger.line.clear();
      for (std::size_t i = 0; i < line.size(); ++i) {
        try {
          p->trigger.line.push_back(line[i].as<double>());
        } catch (const YAML::Exception&) {
          r.Fail(k + ".line", at, "expected [ax, ay, bx, by] in pixels");
        }
      }
    }
  }
  if (const YAML::Node d = n["device"]) {
    const std::string k = "perception.device";
    r.ExpectMap(d, k, {"latency_ms", "jitter_ms", "budget_ms"});
    r.Number(d, k, "latency_ms", &p->device.latency_ms);
    r.Number(d, k, "jitter_ms", &p->device.jitter_ms);
    r.Number(d, k, "budget_ms", &p->device.budget_ms);
  }
  if (const YAML::Node c = n["calibration"]) {
    const std::string k = "perception.calibration";
    r.ExpectMap(c, k, {"passes", "speed"});
    r.Integer(c, k, "passes", &p->calibration.passes);
    r.Number(c, k, "speed", &p->calibration.speed);
  }
}

// One key of a section, read by kind.
struct Field {
  const char* name;
  double* number = nullptr;
  int* integer = nullptr;
  std::string* text = nullptr;
  Eigen::Vector3d* vector = nullptr;
  Range* range = nullptr;
  bool* flag = nullptr;
};
Field Num(const char* n, double* v) { return {n, v}; }
Field Int(const char* n, int* v) { return {n, nullptr, v}; }
Field Text(const char* n, std::string* v) { return {n, nullptr, nullptr, v}; }
Field Vec(const char* n, Eigen::Vector3d* v) { return {n, nullptr, nullptr, nullptr, v}; }
Field Span(const char* n, Range* v) { return {n, nullptr, nullptr, nullptr, nullptr, v}; }
Field Flag(const char* n, bool* v) { return {n, nullptr, nullptr, nullptr, nullptr, nullptr, v}; }

void ReadFields(SceneReader& r, const YAML::Node& n, const std::string& path,
                const std::vector<Field>& fields, std::vector<std::string> sections = {}) {
  std::vector<std::string> names = sections;
  for (const Field& f : fields) names.push_back(f.name);
  r.ExpectMapKeys(n, path, names);
  for (const Field& f : fields) {
    if (f.number) r.Number(n, path, f.name, f.number);
    if (f.integer) r.Integer(n, path, f.name, f.integer);
    if (f.text) r.String(n, path, f.name, f.text);
    if (f.vector) r.Vector3(n, path, f.name, f.vector);
    if (f.range) r.RangeOf(n, path, f.name, f.range);
    if (f.flag) r.Bool(n, path, f.name, f.flag);
  }
}

// The dataset section: what `silbench dataset` renders, randomises and augments.
void ReadDataset(SceneReader& r, const YAML::Node& n, DatasetConfig* d) {
  const std::string p = "dataset";
  ReadFields(
      r, n, p,
      {Text("camera", &d->camera), Text("class_name", &d->class_name),
       Flag("stem_class", &d->stem_class), Int("frames_per_sequence", &d->frames_per_sequence),
       Int("frame_stride", &d->frame_stride), Int("views_per_cluster", &d->views_per_cluster),
       Num("min_visible_fraction", &d->min_visible_fraction),
       Int("min_visible_pixels", &d->min_visible_pixels),
       Text("low_visibility", &d->low_visibility)},
      {"randomize", "augment"});
  if (const YAML::Node z = n["randomize"]) {
    const std::string q = p + ".randomize";
    DatasetRandomization& x = d->randomize;
    ReadFields(r, z, q, {},
               {"lighting", "colors", "textures", "belt_speed", "targets", "camera_pose",
                "distractors", "occluders", "sensor_noise"});
    if (const YAML::Node m = z["lighting"]) {
      const std::string k = q + ".lighting";
      ReadFields(r, m, k,
                 {Flag("enabled", &x.lighting.enabled), Span("intensity", &x.lighting.intensity),
                  Span("warmth", &x.lighting.warmth)},
                 {"modes"});
      if (const YAML::Node modes = m["modes"]) {
        if (!modes.IsSequence()) {
          r.Fail(k + ".modes", SceneReader::LineOf(modes),
                 "expected a list, e.g. [sunny, cloudy, backlit]");
        }
        x.lighting.modes.clear();
        for (std::size_t i = 0; i < modes.size(); ++i) {
          if (!modes[i].IsScalar()) {
            r.Fail(k + ".modes", SceneReader::LineOf(modes[i]),
                   "expected sunny, cloudy or backlit");
          }
          x.lighting.modes.push_back(modes[i].Scalar());
        }
      }
    }
    if (const YAML::Node m = z["colors"]) {
      ReadFields(r, m, q + ".colors",
                 {Flag("enabled", &x.colors.enabled), Num("target_jitter", &x.colors.target_jitter),
                  Flag("background", &x.colors.background),
                  Span("background_value", &x.colors.background_value)});
    }
    if (const YAML::Node m = z["textures"]) {
      ReadFields(r, m, q + ".textures",
                 {Flag("enabled", &x.textures.enabled), Span("scale", &x.textures.scale)});
    }
    if (const YAML::Node m = z["belt_speed"]) {
      ReadFields(r, m, q + ".belt_speed",
                 {Flag("enabled", &x.belt_speed.enabled), Span("speed", &x.belt_speed.speed)});
    }
    if (const YAML::Node m = z["targets"]) {
      ReadFields(r, m, q + ".targets",
                 {Flag("enabled", &x.targets.enabled), Span("diameter", &x.targets.diameter),
                  Span("spacing", &x.targets.spacing), Num("lateral", &x.targets.lateral)});
    }
    if (const YAML::Node m = z["camera_pose"]) {
      ReadFields(r, m, q + ".camera_pose",
                 {Flag("enabled", &x.camera_pose.enabled), Num("position", &x.camera_pose.position),
                  Num("look_at", &x.camera_pose.look_at)});
    }
    for (auto [key, count] :
         {std::pair<const char*, CountRandomization*>{"distractors", &x.distractors},
          {"occluders", &x.occluders}}) {
      if (const YAML::Node m = z[key]) {
        ReadFields(
            r, m, q + "." + key,
            {Flag("enabled", &count->enabled), Int("min", &count->min), Int("max", &count->max)});
      }
    }
    if (const YAML::Node m = z["sensor_noise"]) {
      ReadFields(
          r, m, q + ".sensor_noise",
          {Flag("enabled", &x.sensor_noise.enabled), Span("rgb_std", &x.sensor_noise.rgb_std),
           Span("depth_subpixel", &x.sensor_noise.depth_subpixel),
           Span("exposure_ms", &x.sensor_noise.exposure_ms)});
    }
  }
  if (const YAML::Node g = n["augment"]) {
    const std::string q = p + ".augment";
    DatasetAugmentation& a = d->augment;
    ReadFields(r, g, q, {Text("mode", &a.mode)},
               {"motion_blur", "copy_cut", "brightness", "sharpen"});
    if (const YAML::Node m = g["motion_blur"]) {
      ReadFields(
          r, m, q + ".motion_blur",
          {Flag("enabled", &a.motion_blur.enabled), Num("probability", &a.motion_blur.probability),
           Span("length_px", &a.motion_blur.length_px),
           Span("angle_deg", &a.motion_blur.angle_deg)});
    }
    if (const YAML::Node m = g["copy_cut"]) {
      ReadFields(r, m, q + ".copy_cut",
                 {Flag("enabled", &a.copy_cut.enabled), Num("probability", &a.copy_cut.probability),
                  Int("count", &a.copy_cut.count), Span("size", &a.copy_cut.size),
                  Span("grey", &a.copy_cut.grey)});
    }
    if (const YAML::Node m = g["brightness"]) {
      ReadFields(
          r, m, q + ".brightness",
          {Flag("enabled", &a.brightness.enabled), Num("probability", &a.brightness.probability),
           Span("factor", &a.brightness.factor)});
    }
    if (const YAML::Node m = g["sharpen"]) {
      ReadFields(r, m, q + ".sharpen",
                 {Flag("enabled", &a.sharpen.enabled), Num("probability", &a.sharpen.probability),
                  Span("strength", &a.sharpen.strength)});
    }
  }
}

void ReadScene(SceneReader& r, const YAML::Node& root, SceneConfig* c, std::string* assets_dir) {
  r.ExpectMap(root, "",
              {"seed", "assets_dir", "physics", "belt", "encoder", "targets", "beam_sensor",
               "camera", "lighting", "scenery", "perception", "dataset"});
  if (root["seed"]) {
    long long seed = 0;
    r.Scalar(root, "", "seed", &seed, "a non-negative integer");
    if (seed < 0) r.Fail("seed", SceneReader::LineOf(root["seed"]), "must be >= 0");
    c->seed = static_cast<std::uint64_t>(seed);
  }
  r.String(root, "", "assets_dir", assets_dir);

  if (const YAML::Node n = root["physics"]) {
    r.ExpectMap(n, "physics", {"rate_hz", "gravity"});
    r.Number(n, "physics", "rate_hz", &c->physics.rate_hz);
    r.Number(n, "physics", "gravity", &c->physics.gravity);
  }
  if (const YAML::Node n = root["belt"]) {
    const std::string p = "belt";
    r.ExpectMap(n, p,
                {"length", "width", "thickness", "top_z", "speed", "ramp_time", "ripple_amplitude",
                 "ripple_frequency", "friction", "restitution", "color", "frame_color", "asset",
                 "texture_tile"});
    BeltConfig& b = c->belt;
    r.Number(n, p, "length", &b.length);
    r.Number(n, p, "width", &b.width);
    r.Number(n, p, "thickness", &b.thickness);
    r.Number(n, p, "top_z", &b.top_z);
    r.Number(n, p, "speed", &b.speed);
    r.Number(n, p, "ramp_time", &b.ramp_time);
    r.Number(n, p, "ripple_amplitude", &b.ripple_amplitude);
    r.Number(n, p, "ripple_frequency", &b.ripple_frequency);
    r.Number(n, p, "friction", &b.friction);
    r.Number(n, p, "restitution", &b.restitution);
    r.Vector3(n, p, "color", &b.color);
    r.Vector3(n, p, "frame_color", &b.frame_color);
    r.String(n, p, "asset", &b.asset);
    r.Number(n, p, "texture_tile", &b.texture_tile);
  }
  if (const YAML::Node n = root["encoder"]) {
    r.ExpectMap(n, "encoder", {"pulses_per_metre", "window"});
    r.Number(n, "encoder", "pulses_per_metre", &c->encoder.pulses_per_metre);
    r.Number(n, "encoder", "window", &c->encoder.window);
  }
  if (const YAML::Node n = root["targets"]) {
    const std::string p = "targets";
    r.ExpectMap(
        n, p,
        {"count", "spacing", "spacing_jitter", "first_x", "tube", "list", "friction", "asset"});
    TargetsConfig& t = c->targets;
    r.Integer(n, p, "count", &t.count);
    r.Number(n, p, "spacing", &t.spacing);
    r.Number(n, p, "first_x", &t.first_x);
    r.Number(n, p, "spacing_jitter", &t.spacing_jitter);
    r.Number(n, p, "friction", &t.friction);
    r.String(n, p, "asset", &t.asset);
    if (const YAML::Node tube = n["tube"]) ReadTube(r, tube, "targets.tube", &t.tube, false);
    if (const YAML::Node list = n["list"]) {
      if (!list.IsSequence()) r.Fail("targets.list", SceneReader::LineOf(list), "expected a list");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string k = "targets.list[" + std::to_string(i) + "]";
        r.NoteLine(k, SceneReader::LineOf(list[i]));
        TargetSpec spec = t.tube;
        ReadTube(r, list[i], k, &spec, true);
        t.list.push_back(spec);
      }
    }
  }
  if (const YAML::Node n = root["beam_sensor"]) {
    const std::string p = "beam_sensor";
    r.ExpectMap(n, p, {"x", "response_delay_ms", "jitter_ms", "debounce_ms", "overhang", "beams"});
    BeamSensorConfig& s = c->beam_sensor;
    r.Number(n, p, "x", &s.x);
    r.Number(n, p, "response_delay_ms", &s.response_delay_ms);
    r.Number(n, p, "jitter_ms", &s.jitter_ms);
    r.Number(n, p, "debounce_ms", &s.debounce_ms);
    r.Number(n, p, "overhang", &s.overhang);
    if (const YAML::Node beams = n["beams"]) {
      if (!beams.IsSequence()) {
        r.Fail("beam_sensor.beams", SceneReader::LineOf(beams), "expected a list of beams");
      }
      s.beams.clear();
      for (std::size_t i = 0; i < beams.size(); ++i) {
        const std::string k = "beam_sensor.beams[" + std::to_string(i) + "]";
        r.NoteLine(k, SceneReader::LineOf(beams[i]));
        r.ExpectMap(beams[i], k, {"z", "dx"});
        BeamConfig b;
        r.Number(beams[i], k, "z", &b.z);
        r.Number(beams[i], k, "dx", &b.dx);
        s.beams.push_back(b);
      }
    }
  }
  if (const YAML::Node n = root["camera"]) {
    const std::string p = "camera";
    r.ExpectMap(n, p,
                {"position", "look_at", "up", "width", "height", "hfov_deg", "fps",
                 "first_frame_time", "exposure_ms", "motion_blur", "blur_subframes",
                 "blur_max_step_px", "rgb_noise_std", "near", "far", "depth"});
    CameraConfig& k = c->camera;
    r.Vector3(n, p, "position", &k.position);
    r.Vector3(n, p, "look_at", &k.look_at);
    r.Vector3(n, p, "up", &k.up);
    r.Integer(n, p, "width", &k.width);
    r.Integer(n, p, "height", &k.height);
    r.Number(n, p, "hfov_deg", &k.hfov_deg);
    r.Number(n, p, "fps", &k.fps);
    r.Number(n, p, "first_frame_time", &k.first_frame_time);
    r.Number(n, p, "exposure_ms", &k.exposure_ms);
    r.Bool(n, p, "motion_blur", &k.motion_blur);
    r.Integer(n, p, "blur_subframes", &k.blur_subframes);
    r.Number(n, p, "blur_max_step_px", &k.blur_max_step_px);
    r.Number(n, p, "rgb_noise_std", &k.rgb_noise_std);
    r.Number(n, p, "near", &k.near);
    r.Number(n, p, "far", &k.far);
    if (const YAML::Node d = n["depth"]) ReadDepth(r, d, "camera.depth", &k.depth);
  }
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->lighting);
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["perception"]) ReadPerception(r, n, &c->perception);
  if (const YAML::Node n = root["scenery"]) {
    const std::string p = "scenery";
    r.ExpectMap(n, p, {"floor", "floor_color", "wall", "wall_y", "wall_color", "box_asset"});
    r.Bool(n, p, "floor", &c->scenery.floor);
    r.Vector3(n, p, "floor_color", &c->scenery.floor_color);
    r.Bool(n, p, "wall", &c->scenery.wall);
    r.Number(n, p, "wall_y", &c->scenery.wall_y);
    r.Vector3(n, p, "wall_color", &c->scenery.wall_color);
    r.String(n, p, "box_asset", &c->scenery.box_asset);
  }
}

// Applies "a.b.c=value" to the YAML tree, creating maps on the way.
void ApplyOverride(YAML::Node root, const std::string& key, const std::string& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw InputError("--set " + key + "=" + value, key, 0, "empty key segment");
    parts.push_back(part);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + key + "=" + value, key, 0, "value is not valid YAML: " + e.msg);
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next && !next.IsMap()) {
      throw InputError("--set " + key + "=" + value, key, 0,
                       "'" + parts[i] + "' is not a section of keys");
    }
    if (!next) next = YAML::Node(YAML::NodeType::Map);
    chain.back()[parts[i]] = next;
    chain.push_back(chain.back()[parts[i]]);
  }
  chain.back()[parts.back()] = parsed;
}

// Applies the --set overrides to `root` (both benches); returns them by key.
std::map<std::string, std::string> ApplyOverrides(YAML::Node root,
                                                  const SceneLoadOptions& options) {
  std::map<std::string, std::string> overrides;
  for (const std::string& kv : options.overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--set " + kv, "", 0, "expected key=value, for example belt.speed=0.5");
    }
    const std::string key = kv.substr(0, eq);
    const std::string value = kv.substr(eq + 1);
    ApplyOverride(root, key, value);
    overrides[key] = value;
  }
  return overrides;
}

SceneConfig Build(YAML::Node root, const std::string& display_name, const std::string& base_dir,
                  const SceneLoadOptions& options) {
  if (!root || root.IsNull()) throw InputError(display_name, "", 0, "the scene file is empty");
  if (!root.IsMap()) throw InputError(display_name, "", 1, "a scene file must be a map of keys");
  const std::map<std::string, std::string> overrides = ApplyOverrides(root, options);
  SceneReader reader(display_name, overrides);
  SceneConfig config;
  std::string assets_dir = "../assets";
  ReadScene(reader, root, &config, &assets_dir);
  if (options.seed) config.seed = *options.seed;
  config.source_file = display_name;
  fs::path dir =
      options.assets_dir.empty() ? fs::path(base_dir) / assets_dir : fs::path(options.assets_dir);
  config.assets_dir = dir.lexically_normal().string();

  try {
    config.Validate();
  } catch (const ConfigError& e) {
    reader.Fail(e.key, reader.LineFor(e.key), e.message);
  }
  // Assets must exist before anything is written.
  const std::pair<const char*, std::string> assets[] = {
      {"belt.asset", config.belt.asset},
      {"targets.asset", config.targets.asset},
      {"scenery.box_asset", config.scenery.box_asset}};
  for (const auto& [key, name] : assets) {
    const fs::path p(name);
    if (p.is_absolute() || name.find("..") != std::string::npos) {
      reader.Fail(key, reader.LineFor(key),
                  "asset names are relative to the assets folder and may not contain '..'");
    }
    const fs::path full = fs::path(config.assets_dir) / p;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) {
      reader.Fail(key, reader.LineFor(key), "asset not found: " + full.string());
    }
  }
  return config;
}

void ReadLitchiScene(SceneReader& r, const YAML::Node& root, LitchiSceneConfig* c,
                     std::string* assets_dir) {
  r.ExpectMap(root, "",
              {"bench", "seed", "assets_dir", "physics", "cluster", "settle", "stereo", "rgbd",
               "lighting", "background_color", "picking", "dataset"});
  if (root["seed"]) {
    long long seed = 0;
    r.Scalar(root, "", "seed", &seed, "a non-negative integer");
    if (seed < 0) r.Fail("seed", SceneReader::LineOf(root["seed"]), "must be >= 0");
    c->seed = static_cast<std::uint64_t>(seed);
  }
  r.String(root, "", "assets_dir", assets_dir);
  r.Vector3(root, "", "background_color", &c->background_color);
  if (const YAML::Node n = root["physics"]) {
    ReadFields(r, n, "physics",
               {Num("rate_hz", &c->physics.rate_hz), Num("gravity", &c->physics.gravity)});
  }
  if (const YAML::Node n = root["cluster"]) {
    ClusterConfig& k = c->cluster;
    ReadFields(r, n, "cluster",
               {Vec("anchor", &k.anchor),
                Int("fruits_min", &k.fruits_min),
                Int("fruits_max", &k.fruits_max),
                Span("fruit_diameter", &k.fruit_diameter),
                Span("fruit_mass", &k.fruit_mass),
                Num("fruit_irregularity", &k.fruit_irregularity),
                Span("main_stem_length", &k.main_stem_length),
                Num("main_stem_diameter", &k.main_stem_diameter),
                Int("main_stem_segments", &k.main_stem_segments),
                Span("main_stem_tilt_deg", &k.main_stem_tilt_deg),
                Span("azimuth_deg", &k.azimuth_deg),
                Int("primary_stalks_min", &k.primary_stalks_min),
                Int("primary_stalks_max", &k.primary_stalks_max),
                Span("stalk_length", &k.stalk_length),
                Num("stalk_diameter", &k.stalk_diameter),
                Int("stalk_segments", &k.stalk_segments),
                Span("stalk_spread_deg", &k.stalk_spread_deg),
                Span("pedicel_length", &k.pedicel_length),
                Num("pedicel_diameter", &k.pedicel_diameter),
                Num("joint_stiffness", &k.joint_stiffness),
                Num("joint_damping", &k.joint_damping),
                Num("wood_density", &k.wood_density),
                Num("picking_offset", &k.picking_offset),
                Int("leaves_min", &k.leaves_min),
                Int("leaves_max", &k.leaves_max),
                Span("leaf_length", &k.leaf_length),
                Vec("fruit_color", &k.fruit_color),
                Vec("stem_color", &k.stem_color),
                Vec("leaf_color", &k.leaf_color),
                Vec("branch_color", &k.branch_color),
                Num("color_variation", &k.color_variation)});
  }
  if (const YAML::Node n = root["settle"]) {
    SettleConfig& k = c->settle;
    ReadFields(r, n, "settle",
               {Num("max_time", &k.max_time), Num("kinetic_energy", &k.kinetic_energy),
                Num("hold_time", &k.hold_time), Num("wind_force", &k.wind_force),
                Num("wind_time", &k.wind_time), Num("wind_until", &k.wind_until)});
  }
  if (const YAML::Node n = root["stereo"]) {
    StereoRigConfig& k = c->stereo;
    ReadFields(
        r, n, "stereo",
        {Vec("position", &k.position), Int("width", &k.width), Int("height", &k.height),
         Num("fx", &k.fx), Num("fy", &k.fy), Num("baseline", &k.baseline),
         Num("error_rotation_deg", &k.error_rotation_deg),
         Num("error_translation", &k.error_translation), Num("rgb_noise_std", &k.rgb_noise_std)});
  }
  if (const YAML::Node n = root["rgbd"]) {
    LitchiRgbdConfig& k = c->rgbd;
    ReadFields(r, n, "rgbd",
               {Vec("position", &k.position), Int("width", &k.width), Int("height", &k.height),
                Num("hfov_deg", &k.hfov_deg), Num("rgb_noise_std", &k.rgb_noise_std)},
               {"depth"});
    if (const YAML::Node d = n["depth"]) ReadDepth(r, d, "rgbd.depth", &k.depth);
  }
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->lighting);
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["picking"]) {
    PickingSettings& k = c->picking;
    ReadFields(r, n, "picking",
               {Int("histogram_smoothing", &k.histogram_smoothing),
                Int("peak_separation", &k.peak_separation),
                Int("kmeans_iterations", &k.kmeans_iterations),
                Num("kmeans_epsilon", &k.kmeans_epsilon),
                Num("min_region_area", &k.min_region_area),
                Num("roi_width", &k.roi_width),
                Num("roi_height", &k.roi_height),
                Int("harris_block", &k.harris_block),
                Int("harris_aperture", &k.harris_aperture),
                Num("harris_k", &k.harris_k),
                Num("harris_quality", &k.harris_quality),
                Int("max_corners", &k.max_corners),
                Num("min_corner_distance", &k.min_corner_distance),
                Num("circle_radius", &k.circle_radius),
                Int("stem_threshold", &k.stem_threshold),
                Num("hough_rho", &k.hough_rho),
                Num("hough_theta_deg", &k.hough_theta_deg),
                Int("hough_threshold", &k.hough_threshold),
                Num("hough_min_length", &k.hough_min_length),
                Num("hough_max_gap", &k.hough_max_gap),
                Num("canny_low", &k.canny_low),
                Num("canny_high", &k.canny_high),
                Num("midline_height", &k.midline_height),
                Int("sgbm_min_disparity", &k.sgbm_min_disparity),
                Int("sgbm_num_disparities", &k.sgbm_num_disparities),
                Int("sgbm_block_size", &k.sgbm_block_size),
                Int("sgbm_uniqueness_ratio", &k.sgbm_uniqueness_ratio),
                Int("sgbm_p1", &k.sgbm_p1),
                Int("sgbm_p2", &k.sgbm_p2),
                Int("sgbm_disp12_max_diff", &k.sgbm_disp12_max_diff),
                Int("sgbm_speckle_window", &k.sgbm_speckle_window),
                Int("sgbm_speckle_range", &k.sgbm_speckle_range),
                Int("sgbm_pre_filter_cap", &k.sgbm_pre_filter_cap),
                Text("sgbm_mode", &k.sgbm_mode),
                Int("disparity_window", &k.disparity_window),
                Num("disparity_min_fraction", &k.disparity_min_fraction),
                Num("disparity_max_spread", &k.disparity_max_spread),
                Num("r1", &k.r1),
                Num("r2", &k.r2),
                Num("type_b_offset", &k.type_b_offset),
                Num("fruit_radius_offset", &k.fruit_radius_offset)});
  }
}

YAML::Node ParseFile(const std::string& path, std::string* base_dir) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec))
    throw InputError(path, "", 0, "cannot open the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  const fs::path base = fs::path(path).parent_path();
  *base_dir = base.empty() ? "." : base.string();
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    throw InputError(path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, "invalid YAML: " + e.msg);
  }
}

}  // namespace

SceneConfig LoadSceneFromString(const std::string& yaml_text, const std::string& display_name,
                                const std::string& base_dir, const SceneLoadOptions& options) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(display_name, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
                     "invalid YAML: " + e.msg);
  }
  return Build(root, display_name, base_dir, options);
}

SceneConfig LoadScene(const std::string& path, const SceneLoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) {
    throw InputError(path, "", 0, "cannot open the scene file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const fs::path base = fs::path(path).parent_path();
  return LoadSceneFromString(ss.str(), path, base.empty() ? "." : base.string(), options);
}

std::string SceneBench(const std::string& path) {
  std::string base;
  const YAML::Node root = ParseFile(path, &base);
  if (root && root.IsMap() && root["bench"]) {
    try {
      return root["bench"].as<std::string>();
    } catch (const YAML::Exception&) {
      throw InputError(path, "bench", SceneReader::LineOf(root["bench"]), "expected a word");
    }
  }
  return "tube";
}

LitchiSceneConfig LoadLitchiScene(const std::string& path, const SceneLoadOptions& options) {
  std::string base_dir;
  YAML::Node root = ParseFile(path, &base_dir);
  if (!root || root.IsNull()) throw InputError(path, "", 0, "the scene file is empty");
  if (!root.IsMap()) throw InputError(path, "", 1, "a scene file must be a map of keys");
  const std::map<std::string, std::string> overrides = ApplyOverrides(root, options);
  SceneReader reader(path, overrides);
  std::string bench;
  reader.String(root, "", "bench", &bench);
  if (bench != "litchi") {
    reader.Fail("bench", root["bench"] ? SceneReader::LineOf(root["bench"]) : 0,
                bench.empty() ? "missing: a litchi scene says bench: litchi"
                              : "expected litchi, got '" + bench + "'");
  }
  LitchiSceneConfig config;
  std::string assets_dir = "../assets";
  ReadLitchiScene(reader, root, &config, &assets_dir);
  if (options.seed) config.seed = *options.seed;
  config.source_file = path;
  const fs::path dir =
      options.assets_dir.empty() ? fs::path(base_dir) / assets_dir : fs::path(options.assets_dir);
  config.assets_dir = dir.lexically_normal().string();
  try {
    config.Validate();
  } catch (const ConfigError& e) {
    reader.Fail(e.key, reader.LineFor(e.key), e.message);
  }
  for (const char* asset : {"fruit.gltf", "stem.gltf", "leaf.gltf", "box.gltf"}) {
    std::error_code ec;
    if (!fs::is_regular_file(fs::path(config.assets_dir) / asset, ec)) {
      reader.Fail(
          "assets_dir", reader.LineFor("assets_dir"),
          std::string("asset not found: ") + (fs::path(config.assets_dir) / asset).string());
    }
  }
  return config;
}

}  // namespace silbench::sim
