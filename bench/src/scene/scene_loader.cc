// The scene loader: the entry points (LoadScene, LoadLitchiScene, SceneBench), the --set
// overrides, the checks after reading (assets, models, perception.external), and the schema of the
// sections both benches share (lighting, render, depth, seed, detector, tracker, dataset). Each
// bench's own sections: tube_bench_schema.cc and litchi_bench_schema.cc (scene_schema.h).
#include "silbench/bench/scene/scene_loader.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "error_source_schema.h"
#include "model_probes.h"
#include "scene_schema.h"
#include "silbench/core/errors.h"
#include "yaml_reader.h"

namespace silbench::bench {
namespace {

namespace fs = std::filesystem;

void ReadDatasetRandomization(YamlReader& r, const YAML::Node& z, const std::string& q,
                              DatasetRandomization* x) {
  ReadFields(r, z, q, {},
             {"lighting", "colors", "textures", "belt_speed", "targets", "camera_pose",
              "distractors", "occluders", "sensor_noise"});
  if (const YAML::Node m = z["lighting"]) {
    const std::string k = q + ".lighting";
    ReadFields(r, m, k,
               {Flag("enabled", &x->lighting.enabled), Span("intensity", &x->lighting.intensity),
                Span("warmth", &x->lighting.warmth)},
               {"modes"});
    if (const YAML::Node modes = m["modes"]) {
      if (!modes.IsSequence()) {
        r.Fail(k + ".modes", YamlReader::LineOf(modes),
               "expected a list, e.g. [sunny, cloudy, backlit]");
      }
      x->lighting.modes.clear();
      for (std::size_t i = 0; i < modes.size(); ++i) {
        LightMode mode = LightMode::kSunny;
        r.Choice(modes[i], k + ".modes",
                 {{"sunny", LightMode::kSunny},
                  {"cloudy", LightMode::kCloudy},
                  {"backlit", LightMode::kBacklit}},
                 &mode);
        x->lighting.modes.push_back(mode);
      }
    }
  }
  const std::vector<std::pair<const char*, std::vector<Field>>> sections{
      {"colors",
       {Flag("enabled", &x->colors.enabled), Num("target_jitter", &x->colors.target_jitter),
        Flag("background", &x->colors.background),
        Span("background_value", &x->colors.background_value)}},
      {"textures", {Flag("enabled", &x->textures.enabled), Span("scale", &x->textures.scale)}},
      {"belt_speed",
       {Flag("enabled", &x->belt_speed.enabled), Span("speed", &x->belt_speed.speed)}},
      {"targets",
       {Flag("enabled", &x->targets.enabled), Span("diameter", &x->targets.diameter),
        Span("spacing", &x->targets.spacing), Num("lateral", &x->targets.lateral)}},
      {"camera_pose",
       {Flag("enabled", &x->camera_pose.enabled), Num("position", &x->camera_pose.position),
        Num("look_at", &x->camera_pose.look_at)}},
      {"distractors",
       {Flag("enabled", &x->distractors.enabled), Int("min", &x->distractors.min),
        Int("max", &x->distractors.max)}},
      {"occluders",
       {Flag("enabled", &x->occluders.enabled), Int("min", &x->occluders.min),
        Int("max", &x->occluders.max)}},
      {"sensor_noise",
       {Flag("enabled", &x->sensor_noise.enabled), Span("rgb_std", &x->sensor_noise.rgb_std),
        Span("depth_subpixel", &x->sensor_noise.depth_subpixel),
        Span("exposure_ms", &x->sensor_noise.exposure_ms)}}};
  for (const auto& [name, fields] : sections) {
    if (const YAML::Node m = z[name]) ReadFields(r, m, q + "." + name, fields);
  }
}

void ReadDatasetAugmentation(YamlReader& r, const YAML::Node& g, const std::string& q,
                             DatasetAugmentation* a) {
  ReadFields(r, g, q,
             {Pick("mode", &a->mode,
                   {{"random", AugmentMode::kRandom}, {"expand", AugmentMode::kExpand}})},
             {"motion_blur", "copy_cut", "brightness", "sharpen"});
  const std::vector<std::pair<const char*, std::vector<Field>>> sections{
      {"motion_blur",
       {Flag("enabled", &a->motion_blur.enabled), Num("probability", &a->motion_blur.probability),
        Span("length_px", &a->motion_blur.length_px),
        Span("angle_deg", &a->motion_blur.angle_deg)}},
      {"copy_cut",
       {Flag("enabled", &a->copy_cut.enabled), Num("probability", &a->copy_cut.probability),
        Int("count", &a->copy_cut.count), Span("size", &a->copy_cut.size),
        Span("grey", &a->copy_cut.grey)}},
      {"brightness",
       {Flag("enabled", &a->brightness.enabled), Num("probability", &a->brightness.probability),
        Span("factor", &a->brightness.factor)}},
      {"sharpen",
       {Flag("enabled", &a->sharpen.enabled), Num("probability", &a->sharpen.probability),
        Span("strength", &a->sharpen.strength)}}};
  for (const auto& [name, fields] : sections) {
    if (const YAML::Node m = g[name]) ReadFields(r, m, q + "." + name, fields);
  }
}

}  // namespace

namespace scene_schema {

void ReadLighting(YamlReader& r, const YAML::Node& n, sim::LightingConfig* l) {
  ReadFields(r, n, "lighting",
             {Vec("sun_direction", &l->sun_direction), Vec("sun_color", &l->sun_color),
              Vec("ambient", &l->ambient), Num("illuminance_lux", &l->illuminance_lux),
              Flag("shadows", &l->shadows)});
}

// A list of static props: each {[shape: box | leaf,] position, size, yaw_deg, pitch_deg, color}.
Field Props(const char* name, std::vector<sim::PropConfig>* out, bool shapes) {
  return {
      name, [name, out, shapes](YamlReader& r, const YAML::Node& m, const std::string& p) {
        const YAML::Node list = m[name];
        if (!list) return;
        const std::string key = YamlReader::Join(p, name);
        if (!list.IsSequence()) r.Fail(key, YamlReader::LineOf(list), "expected a list of props");
        out->clear();
        for (std::size_t i = 0; i < list.size(); ++i) {
          const std::string k = key + "[" + std::to_string(i) + "]";
          r.NoteLine(k, YamlReader::LineOf(list[i]));
          sim::PropConfig prop;
          std::vector<Field> fields{Vec("position", &prop.position), Vec("size", &prop.size),
                                    Num("yaw_deg", &prop.yaw_deg),
                                    Num("pitch_deg", &prop.pitch_deg), Vec("color", &prop.color)};
          if (shapes) {
            fields.insert(fields.begin(),
                          Pick("shape", &prop.shape,
                               {{"box", sim::PropShape::kBox}, {"leaf", sim::PropShape::kLeaf}}));
          }
          ReadFields(r, list[i], k, fields);
          out->push_back(prop);
        }
      }};
}

// render: which OpenGL backend draws the frames (the pixels are the same on llvmpipe either way).
void ReadRender(YamlReader& r, const YAML::Node& n, sim::render::GlBackend* backend) {
  ReadFields(r, n, "render",
             {Pick("backend", backend,
                   {{"auto", sim::render::GlBackend::kAuto},
                    {"osmesa", sim::render::GlBackend::kOsMesa},
                    {"egl", sim::render::GlBackend::kEgl}})});
}

void ReadDepth(YamlReader& r, const YAML::Node& n, const std::string& p,
               sim::render::DepthNoiseConfig* d) {
  ReadFields(r, n, p,
             {Flag("noise", &d->enabled), Num("baseline", &d->baseline),
              Num("hfov_deg", &d->hfov_deg), Num("subpixel", &d->subpixel),
              Num("quantization", &d->quantization), Num("min_range", &d->min_range),
              Num("max_range", &d->max_range), Num("edge_jump", &d->edge_jump),
              Pick("model", &d->model,
                   {{"iid", sim::render::DepthNoiseConfig::Model::kIid},
                    {"stereo_matching", sim::render::DepthNoiseConfig::Model::kStereoMatching}}),
              Int("window_px", &d->window_px), Num("flying_fraction", &d->flying_fraction),
              Int("dark_level", &d->dark_level), Int("saturated_level", &d->saturated_level)});
}

void ReadSeed(YamlReader& r, const YAML::Node& root, std::uint64_t* seed) {
  if (!root["seed"]) return;
  long long v = 0;
  r.Scalar(root, "", "seed", &v, "a non-negative integer");
  if (v < 0) r.Fail("seed", YamlReader::LineOf(root["seed"]), "must be >= 0");
  *seed = static_cast<std::uint64_t>(v);
}

// `key`'s list of class ids (a model's classes to keep), when the section `d` has one.
void ReadClassList(YamlReader& r, const YAML::Node& d, const std::string& key,
                   std::vector<int>* classes) {
  const YAML::Node list = d["classes"];
  if (!list) return;
  if (!list.IsSequence()) r.Fail(key, YamlReader::LineOf(list), "expected a list of class ids");
  classes->clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    classes->push_back(
        static_cast<int>(r.IntegerIn(list[i], key + "[" + std::to_string(i) + "]", 0, 9999)));
  }
}

// A detector section (perception.detector, preposition.detector); `error_model`: the section may
// have one (the trigger pipeline applies it; the pre-positioning does not).
void ReadDetector(YamlReader& r, const YAML::Node& d, const std::string& path,
                  perception::DetectorConfig* detector, bool error_model,
                  std::vector<std::string> more_sections) {
  {
    perception::DetectorConfig& k = *detector;
    perception::ClassicalDetectorConfig& s = k.classical;
    perception::OnnxDetectorConfig& o = k.onnx;
    ReadFields(r, d, path,
               {Pick("kind", &k.kind,
                     {{"classical", perception::DetectorKind::kClassical},
                      {"onnx", perception::DetectorKind::kOnnx}}),
                Num("hue_min", &s.hue_min),
                Num("hue_max", &s.hue_max),
                Num("sat_min", &s.sat_min),
                Num("sat_max", &s.sat_max),
                Num("val_min", &s.val_min),
                Num("val_max", &s.val_max),
                Int("open_px", &s.open_px),
                Int("close_px", &s.close_px),
                Num("min_area_px", &s.min_area_px),
                Num("max_area_fraction", &s.max_area_fraction),
                Num("min_aspect", &s.min_aspect),
                Num("max_aspect", &s.max_aspect),
                Num("min_score", &s.min_score),
                Flag("depth_gating", &s.depth_gating),
                Num("min_depth", &s.min_depth),
                Num("max_depth", &s.max_depth),
                Text("model", &o.model),
                Int("input_size", &o.input_size),
                Num("conf_thresh", &o.conf_thresh),
                Num("nms_thresh", &o.nms_thresh),
                Int("max_detections", &o.max_detections),
                Pick("resize", &o.resize,
                     {{"letterbox", perception::ResizeMode::kLetterbox},
                      {"stretch", perception::ResizeMode::kStretch}}),
                Pick("layout", &o.layout,
                     {{"auto", perception::YoloLayout::kAuto},
                      {"v8", perception::YoloLayout::kV8},
                      {"v5", perception::YoloLayout::kV5}}),
                Int("threads", &o.threads)},
               [&] {
                 more_sections.push_back("classes");
                 if (error_model) more_sections.push_back("error_model");
                 return more_sections;
               }());
    if (const YAML::Node e = d["error_model"]) ReadErrorModel(r, e, &k.error_model);
    ReadClassList(r, d, path + ".classes", &o.classes);
  }
}

// A ByteTrack section (perception.tracker, fruit_track.tracker), with the caller's own keys.
void ReadTracker(YamlReader& r, const YAML::Node& t, const std::string& path,
                 perception::ByteTrackConfig* tracker, std::vector<Field> more) {
  perception::ByteTrackConfig& s = *tracker;
  std::vector<Field> fields = {Num("track_thresh", &s.track_thresh),
                               Num("low_thresh", &s.low_thresh),
                               Num("new_track_thresh", &s.new_track_thresh),
                               Num("match_thresh", &s.match_thresh),
                               Num("second_match_thresh", &s.second_match_thresh),
                               Num("unconfirmed_match_thresh", &s.unconfirmed_match_thresh),
                               Int("track_buffer", &s.track_buffer),
                               Flag("fuse_score", &s.fuse_score),
                               Pick("compat", &s.compat,
                                    {{"silbench", perception::TrackerCompat::kSilbench},
                                     {"reference", perception::TrackerCompat::kReference}})};
  fields.insert(fields.end(), more.begin(), more.end());
  ReadFields(r, t, path, fields);
}

// The dataset section: what `silbench dataset` renders, randomises and augments.
void ReadDataset(YamlReader& r, const YAML::Node& n, DatasetConfig* d) {
  ReadFields(
      r, n, "dataset",
      {Pick("camera", &d->camera,
            {{"rgbd", DatasetCamera::kRgbd},
             {"left", DatasetCamera::kLeft},
             {"right", DatasetCamera::kRight}}),
       Text("class_name", &d->class_name), Flag("stem_class", &d->stem_class),
       Flag("maturity_classes", &d->maturity_classes),
       Int("frames_per_sequence", &d->frames_per_sequence), Int("frame_stride", &d->frame_stride),
       Int("views_per_cluster", &d->views_per_cluster),
       Num("min_visible_fraction", &d->min_visible_fraction),
       Int("min_visible_pixels", &d->min_visible_pixels),
       Pick("low_visibility", &d->low_visibility,
            {{"drop", LowVisibility::kDrop}, {"flag", LowVisibility::kFlag}})},
      {"randomize", "augment"});
  if (const YAML::Node z = n["randomize"]) {
    ReadDatasetRandomization(r, z, "dataset.randomize", &d->randomize);
  }
  if (const YAML::Node g = n["augment"]) {
    ReadDatasetAugmentation(r, g, "dataset.augment", &d->augment);
  }
}

}  // namespace scene_schema

namespace {

using scene_schema::ReadLitchiScene;
using scene_schema::ReadTubeScene;

// Applies "a.b.c=value" to the YAML tree, creating maps on the way.
void ApplyOverride(YAML::Node root, const std::string& key, const std::string& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw InputError("--set " + key + "=" + value, key, 0, "empty key segment");
    parts.push_back(part);
  }
  const YAML::Node parsed = ParseYamlText(value, "--set " + key + "=" + value);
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

void CheckIsMap(const YAML::Node& root, const std::string& display_name) {
  if (!root || root.IsNull()) throw InputError(display_name, "", 0, "the scene file is empty");
  if (!root.IsMap()) throw InputError(display_name, "", 1, "a scene file must be a map of keys");
}

std::string AssetsDir(const SceneLoadOptions& options, const std::string& base_dir,
                      const std::string& from_file) {
  const fs::path dir =
      options.assets_dir.empty() ? fs::path(base_dir) / from_file : fs::path(options.assets_dir);
  return dir.lexically_normal().string();
}

// Assets must exist before anything is written.
void CheckTubeAssets(const YamlReader& reader, const sim::TubeBenchRigConfig& rig) {
  const std::pair<const char*, std::string> assets[] = {
      {"belt.asset", rig.world.belt.asset},
      {"targets.asset", rig.world.targets.asset},
      {"scenery.box_asset", rig.scenery.box_asset}};
  for (const auto& [key, name] : assets) {
    const fs::path p(name);
    if (p.is_absolute() || name.find("..") != std::string::npos) {
      reader.Fail(key, reader.LineFor(key),
                  "asset names are relative to the assets folder and may not contain '..'");
    }
    const fs::path full = fs::path(rig.assets_dir) / p;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) {
      reader.Fail(key, reader.LineFor(key), "asset not found: " + full.string());
    }
  }
}

// A detector's model (`key`): relative to the scene file's folder when the file gives it, to the
// working directory when --set (or an experiment's set/grid) does; `fallback` when empty.
void ResolveModelPath(const YamlReader& reader, const std::string& base_dir, const std::string& key,
                      const std::string& fallback, std::string* model) {
  if (model->empty()) {
    *model = fallback;
  } else if (fs::path(*model).is_relative() && !reader.Overridden(key)) {
    *model = (fs::path(base_dir) / *model).lexically_normal().string();
  }
}

// perception.external: its working folder absolute (relative to the scene file's folder, which
// is the default; to the working directory when --set gives it), the folder and the program
// there before anything runs.
void ResolveExternal(const YamlReader& reader, const std::string& base_dir,
                     perception::ExternalStackConfig* e) {
  const char* key = "perception.external.working_dir";
  std::string dir = e->working_dir.empty() ? base_dir : e->working_dir;
  if (fs::path(dir).is_relative() && !e->working_dir.empty() && !reader.Overridden(key)) {
    dir = (fs::path(base_dir) / dir).string();
  }
  fs::path absolute = fs::absolute(fs::path(dir)).lexically_normal();
  if (absolute.filename().empty()) absolute = absolute.parent_path();  // "a/b/" -> "a/b"
  e->working_dir = absolute.string();
  std::error_code ec;
  if (!fs::is_directory(e->working_dir, ec)) {
    reader.Fail(key, reader.LineFor(key), "no such folder: " + e->working_dir);
  }
  if (e->command.empty()) return;  // Validate names it
  const std::string& program = e->command.front();
  const char* cmd_key = "perception.external.command[0]";
  std::vector<fs::path> candidates;
  if (program.find('/') != std::string::npos) {
    candidates.push_back(fs::path(e->working_dir) / program);
  } else {
    const char* path = std::getenv("PATH");
    std::string p = path ? path : "/usr/bin:/bin";
    for (std::size_t at = 0; at <= p.size();) {
      const std::size_t end = std::min(p.find(':', at), p.size());
      candidates.push_back(fs::path(p.substr(at, end - at)) / program);
      at = end + 1;
    }
  }
  for (const fs::path& c : candidates) {
    if (fs::is_regular_file(c, ec) && access(c.c_str(), X_OK) == 0) return;
  }
  reader.Fail(cmd_key, reader.LineFor(cmd_key),
              "no executable '" + program + "' " +
                  (program.find('/') != std::string::npos ? "in " + e->working_dir
                                                          : std::string("on PATH")));
}

// perception.detector.model: the shipped model by default.
void ResolveDetectorModel(const YamlReader& reader, const std::string& base_dir,
                          TubeBenchConfig* config) {
  ResolveModelPath(
      reader, base_dir, "perception.detector.model",
      (fs::path(config->rig.assets_dir) / kShippedDetectorModel).lexically_normal().string(),
      &config->pipeline.detector.onnx.model);
}

// An ONNX detector's model (`key`) must load, run and have the kept classes before anything is
// written.
void CheckDetectorModel(const YamlReader& reader, const std::string& key,
                        const perception::DetectorConfig& d) {
  if (d.kind != perception::DetectorKind::kOnnx) return;
  const std::string probe_key = ProbeKey("detector", d.onnx);
  if (ProbePassed(probe_key)) return;
  try {
    const perception::OnnxDetector probe(d.onnx);
    RememberProbe(probe_key);
  } catch (const InputError& e) {
    // A --set argument names the file itself; the scene's key does not.
    reader.Fail(key, reader.LineFor(key),
                reader.Overridden(key) ? e.message() : d.onnx.model + ": " + e.message());
  }
}

TubeBenchConfig Build(YAML::Node root, const std::string& display_name, const std::string& base_dir,
                      const SceneLoadOptions& options) {
  CheckIsMap(root, display_name);
  YamlReader reader(display_name, ApplyOverrides(root, options), options.override_origins);
  TubeBenchConfig config;
  std::string assets_dir = "../assets";
  ReadTubeScene(reader, root, &config, &assets_dir);
  if (options.seed) config.seed = *options.seed;
  config.source_file = display_name;
  config.rig.assets_dir = AssetsDir(options, base_dir, assets_dir);
  ResolveDetectorModel(reader, base_dir, &config);
  if (config.pipeline.stack == perception::PerceptionStack::kExternal) {
    ResolveExternal(reader, base_dir, &config.pipeline.external);
  }
  try {
    config.Validate();
    if (options.for_dataset) config.ValidateDatasetRate();
  } catch (const ConfigError& e) {
    reader.Fail(e);
  }
  CheckTubeAssets(reader, config.rig);
  CheckDetectorModel(reader, "perception.detector.model", config.pipeline.detector);
  return config;
}

std::string BaseDirOf(const std::string& path) {
  const fs::path base = fs::path(path).parent_path();
  return base.empty() ? "." : base.string();
}

LitchiBenchConfig BuildLitchi(YAML::Node root, const std::string& path, const std::string& base_dir,
                              const SceneLoadOptions& options) {
  CheckIsMap(root, path);
  YamlReader reader(path, ApplyOverrides(root, options), options.override_origins);
  std::string bench;
  reader.String(root, "", "bench", &bench);
  if (bench != "litchi") {
    reader.Fail("bench", root["bench"] ? YamlReader::LineOf(root["bench"]) : 0,
                bench.empty() ? "missing: a litchi scene says bench: litchi"
                              : "expected litchi, got '" + bench + "'");
  }
  LitchiBenchConfig config;
  std::string assets_dir = "../assets";
  ReadLitchiScene(reader, root, &config, &assets_dir);
  if (options.seed) config.seed = *options.seed;
  config.source_file = path;
  config.rig.assets_dir = AssetsDir(options, base_dir, assets_dir);
  // The shipped model where none is named, with its classes for the stage unless given.
  const std::string shipped =
      (fs::path(config.rig.assets_dir) / kShippedLitchiModel).lexically_normal().string();
  const auto resolve = [&](const char* key, const std::vector<int>& classes,
                           perception::OnnxDetectorConfig* o) {
    if (o->model.empty() && o->classes.empty()) o->classes = classes;
    ResolveModelPath(reader, base_dir, key, shipped, &o->model);
  };
  resolve("preposition.detector.model", {kShippedLitchiClusterClass},
          &config.preposition.detector.onnx);
  resolve("picking.segmenter.model", {0, 1}, &config.picking.segmenter.net);
  resolve("fruit_track.detector.model", {0, 1}, &config.fruit_track.detector.onnx);
  try {
    config.ResolveDisparityRange();
    config.ResolvePixelScales();
    config.Validate();
  } catch (const ConfigError& e) {
    reader.Fail(e);
  }
  for (const char* asset : {"fruit.gltf", "stem.gltf", "leaf.gltf", "box.gltf"}) {
    const fs::path full = fs::path(config.rig.assets_dir) / asset;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) {
      reader.Fail("assets_dir", reader.LineFor("assets_dir"), "asset not found: " + full.string());
    }
  }
  CheckDetectorModel(reader, "preposition.detector.model", config.preposition.detector);
  CheckDetectorModel(reader, "fruit_track.detector.model", config.fruit_track.detector);
  if (config.picking.segmenter_kind == perception::SegmenterKind::kOnnx) {
    const std::string key = "picking.segmenter.model";
    std::string probe_key = ProbeKey("segmenter", config.picking.segmenter.net);
    if (!probe_key.empty()) probe_key += std::to_string(config.picking.segmenter.mask_threshold);
    try {
      if (!ProbePassed(probe_key)) {
        const perception::OnnxSegmenter probe(config.picking.segmenter);
        RememberProbe(probe_key);
      }
    } catch (const InputError& e) {
      reader.Fail(key, reader.LineFor(key),
                  reader.Overridden(key) ? e.message()
                                         : config.picking.segmenter.net.model + ": " + e.message());
    }
  }
  return config;
}

}  // namespace

TubeBenchConfig LoadSceneFromString(const std::string& yaml_text, const std::string& display_name,
                                    const std::string& base_dir, const SceneLoadOptions& options) {
  return Build(ParseYamlText(yaml_text, display_name), display_name, base_dir, options);
}

TubeBenchConfig LoadScene(const std::string& path, const SceneLoadOptions& options) {
  return Build(ParseYamlFile(path, "scene file"), path, BaseDirOf(path), options);
}

Bench SceneBench(const std::string& path) {
  const YAML::Node root = ParseYamlFile(path, "scene file");
  if (root && root.IsMap() && root["bench"]) {
    try {
      return root["bench"].as<std::string>() == "litchi" ? Bench::kLitchi : Bench::kTube;
    } catch (const YAML::Exception&) {
      throw InputError(path, "bench", YamlReader::LineOf(root["bench"]), "expected a word");
    }
  }
  return Bench::kTube;
}

LitchiBenchConfig LoadLitchiScene(const std::string& path, const SceneLoadOptions& options) {
  return BuildLitchi(ParseYamlFile(path, "scene file"), path, BaseDirOf(path), options);
}

LitchiBenchConfig LoadLitchiSceneFromString(const std::string& yaml_text,
                                            const std::string& display_name,
                                            const std::string& base_dir,
                                            const SceneLoadOptions& options) {
  return BuildLitchi(ParseYamlText(yaml_text, display_name), display_name, base_dir, options);
}

}  // namespace silbench::bench
