// The scene file schema: which key of a scene file fills which field of which module's config.
#include "silbench/experiments/scene/scene_loader.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "error_source_schema.h"
#include "silbench/core/errors.h"
#include "yaml_reader.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

void ReadTube(YamlReader& r, const YAML::Node& n, const std::string& path, sim::TargetSpec* t,
              bool with_x) {
  std::vector<Field> fields{Num("y", &t->y), Num("diameter", &t->diameter),
                            Num("height", &t->height), Num("mass", &t->mass),
                            Vec("color", &t->color)};
  if (with_x) fields.insert(fields.begin(), Num("x", &t->x));
  ReadFields(r, n, path, fields);
}

// A list of maps, each read by `read(node, "path[i]")`.
template <typename Read>
void ReadList(YamlReader& r, const YAML::Node& list, const std::string& path, const char* expected,
              Read read) {
  if (!list.IsSequence()) r.Fail(path, YamlReader::LineOf(list), expected);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = path + "[" + std::to_string(i) + "]";
    r.NoteLine(k, YamlReader::LineOf(list[i]));
    read(list[i], k);
  }
}

void ReadLighting(YamlReader& r, const YAML::Node& n, sim::LightingConfig* l) {
  ReadFields(r, n, "lighting",
             {Vec("sun_direction", &l->sun_direction), Vec("sun_color", &l->sun_color),
              Vec("ambient", &l->ambient), Num("illuminance_lux", &l->illuminance_lux),
              Flag("shadows", &l->shadows)});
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
              Num("max_range", &d->max_range), Num("edge_jump", &d->edge_jump)});
}

void ReadSeed(YamlReader& r, const YAML::Node& root, std::uint64_t* seed) {
  if (!root["seed"]) return;
  long long v = 0;
  r.Scalar(root, "", "seed", &v, "a non-negative integer");
  if (v < 0) r.Fail("seed", YamlReader::LineOf(root["seed"]), "must be >= 0");
  *seed = static_cast<std::uint64_t>(v);
}

void ReadWorld(YamlReader& r, const YAML::Node& root, sim::BenchWorldConfig* w) {
  if (const YAML::Node n = root["physics"]) {
    ReadFields(r, n, "physics",
               {Num("rate_hz", &w->physics.rate_hz), Num("gravity", &w->physics.gravity)});
  }
  if (const YAML::Node n = root["belt"]) {
    sim::BeltConfig& b = w->belt;
    ReadFields(
        r, n, "belt",
        {Num("length", &b.length), Num("width", &b.width), Num("thickness", &b.thickness),
         Num("top_z", &b.top_z), Num("speed", &b.speed), Num("ramp_time", &b.ramp_time),
         Num("ripple_amplitude", &b.ripple_amplitude), Num("ripple_frequency", &b.ripple_frequency),
         Num("friction", &b.friction), Num("restitution", &b.restitution), Vec("color", &b.color),
         Vec("frame_color", &b.frame_color), Text("asset", &b.asset),
         Num("texture_tile", &b.texture_tile)});
  }
  if (const YAML::Node n = root["encoder"]) {
    ReadFields(
        r, n, "encoder",
        {Num("pulses_per_metre", &w->encoder.pulses_per_metre), Num("window", &w->encoder.window)});
  }
  if (const YAML::Node n = root["targets"]) {
    sim::TargetsConfig& t = w->targets;
    ReadFields(r, n, "targets",
               {Int("count", &t.count), Num("spacing", &t.spacing), Num("first_x", &t.first_x),
                Num("spacing_jitter", &t.spacing_jitter), Num("friction", &t.friction),
                Text("asset", &t.asset)},
               {"tube", "list"});
    if (const YAML::Node tube = n["tube"]) ReadTube(r, tube, "targets.tube", &t.tube, false);
    if (const YAML::Node list = n["list"]) {
      ReadList(r, list, "targets.list", "expected a list",
               [&](const YAML::Node& item, const std::string& k) {
                 sim::TargetSpec spec = t.tube;
                 ReadTube(r, item, k, &spec, true);
                 t.list.push_back(spec);
               });
    }
  }
  if (const YAML::Node n = root["beam_sensor"]) {
    sim::BeamSensorConfig& s = w->beam_sensor;
    ReadFields(r, n, "beam_sensor",
               {Num("x", &s.x), Num("response_delay_ms", &s.response_delay_ms),
                Num("jitter_ms", &s.jitter_ms), Num("debounce_ms", &s.debounce_ms),
                Num("overhang", &s.overhang)},
               {"beams"});
    if (const YAML::Node beams = n["beams"]) {
      s.beams.clear();
      ReadList(r, beams, "beam_sensor.beams", "expected a list of beams",
               [&](const YAML::Node& item, const std::string& k) {
                 sim::BeamConfig b;
                 ReadFields(r, item, k, {Num("z", &b.z), Num("dx", &b.dx)});
                 s.beams.push_back(b);
               });
    }
  }
}

void ReadCamera(YamlReader& r, const YAML::Node& n, sim::CameraConfig* k) {
  ReadFields(
      r, n, "camera",
      {Vec("position", &k->position), Vec("look_at", &k->look_at), Vec("up", &k->up),
       Int("width", &k->width), Int("height", &k->height), Num("hfov_deg", &k->hfov_deg),
       Num("fps", &k->fps), Num("first_frame_time", &k->first_frame_time),
       Pick("exposure_mode", &k->exposure_mode,
            {{"auto", sim::render::ExposureMode::kAuto},
             {"shutter_priority", sim::render::ExposureMode::kShutterPriority},
             {"manual", sim::render::ExposureMode::kManual}}),
       Num("exposure_ms", &k->exposure_ms), Num("gain", &k->gain),
       Flag("lens_distortion", &k->lens_distortion), Coefficients("distortion", &k->distortion),
       Flag("motion_blur", &k->motion_blur), Int("blur_subframes", &k->blur_subframes),
       Num("blur_max_step_px", &k->blur_max_step_px), Num("rgb_noise_std", &k->rgb_noise_std),
       Num("near", &k->near), Num("far", &k->far)},
      {"depth", "auto_exposure", "imager"});
  if (const YAML::Node d = n["depth"]) ReadDepth(r, d, "camera.depth", &k->depth);
  if (const YAML::Node a = n["auto_exposure"]) ReadAutoExposure(r, a, &k->auto_exposure);
  if (const YAML::Node m = n["imager"]) ReadImager(r, m, &k->imager);
}

void ReadTriggerLine(YamlReader& r, const YAML::Node& line, const std::string& key,
                     std::vector<double>* out) {
  const int at = YamlReader::LineOf(line);
  if (!line.IsSequence()) r.Fail(key, at, "expected [ax, ay, bx, by] in pixels");
  out->clear();
  for (std::size_t i = 0; i < line.size(); ++i) {
    try {
      out->push_back(line[i].as<double>());
    } catch (const YAML::Exception&) {
      r.Fail(key, at, "expected [ax, ay, bx, by] in pixels");
    }
  }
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
                  std::vector<std::string> more_sections = {}) {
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

// A list of strings (an argv).
Field Words(const char* name, std::vector<std::string>* out) {
  return {
      name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
        const YAML::Node n = m[name];
        if (!n) return;
        const std::string key = YamlReader::Join(p, name);
        if (!n.IsSequence()) r.Fail(key, YamlReader::LineOf(n), "expected a list of words");
        out->clear();
        for (std::size_t i = 0; i < n.size(); ++i) {
          out->push_back(r.As<std::string>(n[i], key + "[" + std::to_string(i) + "]", "a word"));
        }
      }};
}

// perception.external: the device under test as a process (docs/dut_protocol.md).
void ReadExternal(YamlReader& r, const YAML::Node& n, perception::ExternalStackConfig* e) {
  ReadFields(
      r, n, "perception.external",
      {Words("command", &e->command), Text("working_dir", &e->working_dir),
       Pick("mode", &e->mode,
            {{"detections", perception::ExternalMode::kDetections},
             {"events", perception::ExternalMode::kEvents}}),
       Pick("timing", &e->timing,
            {{"modelled", perception::ExternalTiming::kModelled},
             {"measured", perception::ExternalTiming::kMeasured}}),
       Num("timeout_ms", &e->timeout_ms), Num("startup_timeout_ms", &e->startup_timeout_ms)});
}

void ReadPerception(YamlReader& r, const YAML::Node& n, TubeBenchConfig* c) {
  ReadFields(r, n, "perception",
             {Flag("undistort", &c->pipeline.undistort),
              Pick("stack", &c->pipeline.stack,
                   {{"builtin", perception::PerceptionStack::kBuiltin},
                    {"external", perception::PerceptionStack::kExternal}})},
             {"detector", "tracker", "trigger", "device", "calibration", "external"});
  if (const YAML::Node e = n["external"]) ReadExternal(r, e, &c->pipeline.external);
  if (const YAML::Node d = n["detector"]) {
    ReadDetector(r, d, "perception.detector", &c->pipeline.detector, true);
  }
  if (const YAML::Node t = n["tracker"]) {
    ReadTracker(r, t, "perception.tracker", &c->pipeline.tracker, {});
  }
  if (const YAML::Node g = n["trigger"]) {
    perception::TriggerConfig& s = c->pipeline.trigger;
    ReadFields(r, g, "perception.trigger",
               {Pick("box", &s.box,
                     {{"kalman", perception::TrackBoxSource::kKalman},
                      {"detection", perception::TrackBoxSource::kDetection}})},
               {"line"});
    if (const YAML::Node line = g["line"]) {
      ReadTriggerLine(r, line, "perception.trigger.line", &s.line);
    }
  }
  if (const YAML::Node d = n["device"]) {
    ReadFields(r, d, "perception.device",
               {Num("latency_ms", &c->device.latency_ms), Num("jitter_ms", &c->device.jitter_ms),
                Num("budget_ms", &c->device.budget_ms)});
  }
  if (const YAML::Node k = n["calibration"]) {
    ReadFields(r, k, "perception.calibration",
               {Int("passes", &c->calibration.passes), Num("speed", &c->calibration.speed)});
  }
}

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

// The dataset section: what `silbench dataset` renders, randomises and augments.
void ReadDataset(YamlReader& r, const YAML::Node& n, DatasetConfig* d) {
  ReadFields(
      r, n, "dataset",
      {Pick("camera", &d->camera,
            {{"rgbd", DatasetCamera::kRgbd},
             {"left", DatasetCamera::kLeft},
             {"right", DatasetCamera::kRight}}),
       Text("class_name", &d->class_name), Flag("stem_class", &d->stem_class),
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

void ReadTubeScene(YamlReader& r, const YAML::Node& root, TubeBenchConfig* c,
                   std::string* assets_dir) {
  r.ExpectMap(root, "",
              {"seed", "assets_dir", "physics", "belt", "encoder", "targets", "beam_sensor",
               "camera", "lighting", "scenery", "render", "perception", "dataset"});
  ReadSeed(r, root, &c->seed);
  r.String(root, "", "assets_dir", assets_dir);
  ReadWorld(r, root, &c->rig.world);
  if (const YAML::Node n = root["camera"]) ReadCamera(r, n, &c->rig.camera);
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->rig.lighting);
  if (const YAML::Node n = root["render"]) ReadRender(r, n, &c->rig.gl_backend);
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["perception"]) ReadPerception(r, n, c);
  if (const YAML::Node n = root["scenery"]) {
    sim::SceneryConfig& s = c->rig.scenery;
    ReadFields(r, n, "scenery",
               {Flag("floor", &s.floor), Vec("floor_color", &s.floor_color), Flag("wall", &s.wall),
                Num("wall_y", &s.wall_y), Vec("wall_color", &s.wall_color),
                Text("box_asset", &s.box_asset)});
  }
}

// A key that may say `auto` instead of a value of type T (*is_auto is set by what the key says,
// left alone when the key is absent).
template <typename T>
Field OrAuto(const char* name, T* out, bool* is_auto, const char* what) {
  return {name,
          [name, out, is_auto, what](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m[name];
            if (!n) return;
            *is_auto = n.IsScalar() && n.Scalar() == "auto";
            if (!*is_auto) r.Scalar(m, p, name, out, what);
          }};
}

void ReadPicking(YamlReader& r, const YAML::Node& n, LitchiBenchConfig* c) {
  perception::PickingConfig* k = &c->picking;
  PickingScoringConfig* s = &c->scoring;
  perception::KmeansHarrisConfig& m = k->method;
  perception::SgbmConfig& g = k->sgbm;
  ReadFields(r, n, "picking",
             {Int("histogram_smoothing", &m.histogram_smoothing),
              Int("peak_separation", &m.peak_separation),
              Int("kmeans_iterations", &m.kmeans_iterations),
              Num("kmeans_epsilon", &m.kmeans_epsilon),
              Num("min_region_area", &m.min_region_area),
              Num("roi_width", &m.roi_width),
              Num("roi_height", &m.roi_height),
              Int("harris_block", &m.harris_block),
              Int("harris_aperture", &m.harris_aperture),
              Num("harris_k", &m.harris_k),
              Num("harris_quality", &m.harris_quality),
              Int("max_corners", &m.max_corners),
              Num("min_corner_distance", &m.min_corner_distance),
              Num("circle_radius", &m.circle_radius),
              Int("stem_threshold", &m.stem_threshold),
              Num("hough_rho", &m.hough_rho),
              Num("hough_theta_deg", &m.hough_theta_deg),
              Int("hough_threshold", &m.hough_threshold),
              Num("hough_min_length", &m.hough_min_length),
              Num("hough_max_gap", &m.hough_max_gap),
              Num("canny_low", &m.canny_low),
              Num("canny_high", &m.canny_high),
              Num("midline_height", &k->midline_height),
              OrAuto("sgbm_min_disparity", &g.min_disparity, &c->sgbm_min_disparity_auto,
                     "an integer or auto"),
              OrAuto("sgbm_num_disparities", &g.num_disparities, &c->sgbm_num_disparities_auto,
                     "an integer or auto"),
              Int("sgbm_block_size", &g.block_size),
              Int("sgbm_uniqueness_ratio", &g.uniqueness_ratio),
              Int("sgbm_p1", &g.p1),
              Int("sgbm_p2", &g.p2),
              Int("sgbm_disp12_max_diff", &g.disp12_max_diff),
              Int("sgbm_speckle_window", &g.speckle_window),
              Int("sgbm_speckle_range", &g.speckle_range),
              Int("sgbm_pre_filter_cap", &g.pre_filter_cap),
              Pick("sgbm_mode", &g.mode,
                   {{"sgbm_3way", perception::SgbmMode::kSgbm3Way},
                    {"sgbm", perception::SgbmMode::kSgbm},
                    {"hh", perception::SgbmMode::kHh}}),
              Int("disparity_window", &k->disparity.window),
              Num("disparity_min_fraction", &k->disparity.min_fraction),
              Num("disparity_max_spread", &k->disparity.max_spread),
              Num("r1", &s->r1),
              Num("r2", &s->r2),
              Num("type_b_offset", &s->type_b_offset),
              Num("second_cut_stroke", &s->second_cut_stroke),
              Num("fruit_radius_offset", &k->fruit_radius_offset),
              Num("rgbd_depth_band", &k->rgbd_depth_band),
              OrAuto("pixel_scale", &c->pixel_scale, &c->pixel_scale_auto, "a number or auto"),
              Num("fruit_min_radius_px", &k->fruit_split.min_radius_px),
              Num("fruit_min_separation_px", &k->fruit_split.min_separation_px),
              Num("fruit_merge_saddle", &k->fruit_split.merge_saddle),
              Int("fruit_max_fruits", &k->fruit_split.max_fruits),
              Num("fruit_max_hue_deg", &k->fruit_split.max_hue_deg),
              Int("normals_contour_step_px", &k->normals.contour_step_px),
              Num("normals_min_angle_deg", &k->normals.min_angle_deg),
              Num("normals_max_angle_deg", &k->normals.max_angle_deg),
              Num("normals_min_whr", &k->normals.min_whr),
              Num("normals_line_height", &k->normals.line_height),
              Num("normals_alpha", &k->normals.alpha),
              Int("normals_min_normals", &k->normals.min_normals),
              Pick("stereo_calibration", &k->stereo_calibration,
                   {{"procedure", perception::StereoCalibrationSource::kProcedure},
                    {"nominal", perception::StereoCalibrationSource::kNominal}})},
             {"segmenter"});
  if (const YAML::Node g = n["segmenter"]) {
    perception::OnnxSegmenterConfig& o = k->segmenter;
    ReadFields(r, g, "picking.segmenter",
               {Pick("kind", &k->segmenter_kind,
                     {{"classical", perception::SegmenterKind::kClassical},
                      {"onnx", perception::SegmenterKind::kOnnx}}),
                Text("model", &o.net.model), Int("input_size", &o.net.input_size),
                Num("conf_thresh", &o.net.conf_thresh), Num("nms_thresh", &o.net.nms_thresh),
                Int("max_detections", &o.net.max_detections),
                Pick("resize", &o.net.resize,
                     {{"letterbox", perception::ResizeMode::kLetterbox},
                      {"stretch", perception::ResizeMode::kStretch}}),
                Num("mask_threshold", &o.mask_threshold), Int("threads", &o.net.threads)},
               {"classes"});
    ReadClassList(r, g, "picking.segmenter.classes", &o.net.classes);
  }
}

void ReadCluster(YamlReader& r, const YAML::Node& n, sim::ClusterConfig* k) {
  ReadFields(r, n, "cluster",
             {Vec("anchor", &k->anchor),
              Int("fruits_min", &k->fruits_min),
              Int("fruits_max", &k->fruits_max),
              Span("fruit_diameter", &k->fruit_diameter),
              Span("fruit_mass", &k->fruit_mass),
              Num("fruit_irregularity", &k->fruit_irregularity),
              Span("main_stem_length", &k->main_stem_length),
              Num("main_stem_diameter", &k->main_stem_diameter),
              Int("main_stem_segments", &k->main_stem_segments),
              Span("main_stem_tilt_deg", &k->main_stem_tilt_deg),
              Span("azimuth_deg", &k->azimuth_deg),
              Int("primary_stalks_min", &k->primary_stalks_min),
              Int("primary_stalks_max", &k->primary_stalks_max),
              Span("stalk_length", &k->stalk_length),
              Num("stalk_diameter", &k->stalk_diameter),
              Int("stalk_segments", &k->stalk_segments),
              Span("stalk_spread_deg", &k->stalk_spread_deg),
              Span("pedicel_length", &k->pedicel_length),
              Num("pedicel_diameter", &k->pedicel_diameter),
              Int("rachis_forks_min", &k->rachis_forks_min),
              Int("rachis_forks_max", &k->rachis_forks_max),
              Span("rachis_length", &k->rachis_length),
              Num("joint_stiffness", &k->joint_stiffness),
              Num("joint_damping", &k->joint_damping),
              Num("wood_density", &k->wood_density),
              Num("picking_offset", &k->picking_offset),
              Int("leaves_min", &k->leaves_min),
              Int("leaves_max", &k->leaves_max),
              Span("leaf_length", &k->leaf_length),
              Vec("fruit_color", &k->fruit_color),
              Num("half_mature_fraction", &k->half_mature_fraction),
              Vec("half_mature_color", &k->half_mature_color),
              Vec("stem_color", &k->stem_color),
              Vec("leaf_color", &k->leaf_color),
              Vec("branch_color", &k->branch_color),
              Num("color_variation", &k->color_variation)});
}

// orchard.anchors: a list of [x, y, z] points.
Field Anchors(const char* name, std::vector<Eigen::Vector3d>* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m[name];
            if (!n) return;
            const std::string key = YamlReader::Join(p, name);
            if (!n.IsSequence() || n.size() == 0) {
              r.Fail(key, YamlReader::LineOf(n), "expected a list of [x, y, z] points");
            }
            out->clear();
            for (std::size_t i = 0; i < n.size(); ++i) {
              const std::string item = key + "[" + std::to_string(i) + "]";
              if (!n[i].IsSequence() || n[i].size() != 3) {
                r.Fail(item, YamlReader::LineOf(n[i]), "expected a list of 3 numbers");
              }
              Eigen::Vector3d v;
              for (int a = 0; a < 3; ++a) v[a] = r.As<double>(n[i][a], item, "a list of 3 numbers");
              out->push_back(v);
            }
          }};
}

void ReadOrchard(YamlReader& r, const YAML::Node& n, sim::OrchardConfig* k) {
  k->enabled = true;
  ReadFields(
      r, n, "orchard",
      {Anchors("anchors", &k->anchors), Int("clusters", &k->clusters),
       Vec("crown_centre", &k->crown_centre), Num("crown_width", &k->crown_width),
       Num("crown_height", &k->crown_height), Num("crown_depth", &k->crown_depth),
       Num("trunk_diameter", &k->trunk_diameter), Int("compound_leaves", &k->compound_leaves),
       Int("leaflet_pairs_min", &k->leaflet_pairs_min),
       Int("leaflet_pairs_max", &k->leaflet_pairs_max), Span("leaflet_length", &k->leaflet_length),
       Num("front_leaf_fraction", &k->front_leaf_fraction),
       Int("background_trees", &k->background_trees), Vec("ground_color", &k->ground_color),
       Vec("sky_color", &k->sky_color), Vec("wood_color", &k->wood_color)});
}

void ReadPreposition(YamlReader& r, const YAML::Node& n, PrepositionConfig* k) {
  perception::BoxPairingConfig& p = k->pairing;
  ReadFields(r, n, "preposition",
             {Num("min_iou", &p.min_iou), Num("min_similarity", &p.min_similarity),
              Int("row_slack", &p.row_slack), Int("max_disparity", &p.max_disparity),
              Int("min_templates_px", &p.min_templates_px),
              Int("max_correction_px", &p.max_correction_px), Num("match_iou", &k->match_iou),
              Flag("rgbd", &k->rgbd), Span("rgbd_distances", &k->rgbd_distances)},
             {"detector"});
  if (const YAML::Node d = n["detector"]) {
    ReadDetector(r, d, "preposition.detector", &k->detector, false);
  }
}

void ReadFruitTrack(YamlReader& r, const YAML::Node& n, FruitTrackConfig* k) {
  ReadFields(r, n, "fruit_track",
             {Num("distance", &k->distance), Num("height", &k->height), Span("span", &k->span),
              Num("speed", &k->speed), Num("fps", &k->fps), Num("breeze", &k->breeze),
              Num("breeze_time", &k->breeze_time), Num("min_visibility", &k->min_visibility)},
             {"detector", "tracker", "score_thresholds"});
  if (const YAML::Node d = n["detector"]) {
    ReadDetector(r, d, "fruit_track.detector", &k->detector, true, {"half_mature"});
    if (const YAML::Node h = d["half_mature"]) {
      perception::ClassicalDetectorConfig& c = k->half_mature;
      ReadFields(
          r, h, "fruit_track.detector.half_mature",
          {Flag("enabled", &k->half_mature_enabled), Num("hue_min", &c.hue_min),
           Num("hue_max", &c.hue_max), Num("sat_min", &c.sat_min), Num("sat_max", &c.sat_max),
           Num("val_min", &c.val_min), Num("val_max", &c.val_max),
           Num("min_area_px", &c.min_area_px), Num("min_score", &c.min_score)});
    }
  }
  if (const YAML::Node t = n["tracker"]) {
    ReadTracker(r, t, "fruit_track.tracker", &k->tracker, {Num("min_box_area", &k->min_box_area)});
  }
  if (const YAML::Node l = n["score_thresholds"]) {
    const std::string key = "fruit_track.score_thresholds";
    if (!l.IsSequence() || l.size() == 0) {
      r.Fail(key, YamlReader::LineOf(l), "expected a list of scores in [0, 1]");
    }
    k->score_thresholds.clear();
    for (std::size_t i = 0; i < l.size(); ++i) {
      k->score_thresholds.push_back(
          r.As<double>(l[i], key + "[" + std::to_string(i) + "]", "a number"));
    }
  }
}

void ReadLitchiScene(YamlReader& r, const YAML::Node& root, LitchiBenchConfig* c,
                     std::string* assets_dir) {
  r.ExpectMap(root, "",
              {"bench", "seed", "assets_dir", "physics", "cluster", "orchard", "settle", "stereo",
               "rgbd", "lighting", "render", "background_color", "picking", "preposition",
               "fruit_track", "dataset"});
  ReadSeed(r, root, &c->seed);
  r.String(root, "", "assets_dir", assets_dir);
  r.Vector3(root, "", "background_color", &c->rig.background_color);
  if (const YAML::Node n = root["physics"]) {
    sim::PhysicsConfig& p = c->world.physics;
    ReadFields(r, n, "physics", {Num("rate_hz", &p.rate_hz), Num("gravity", &p.gravity)});
  }
  if (const YAML::Node n = root["cluster"]) ReadCluster(r, n, &c->world.cluster);
  if (const YAML::Node n = root["orchard"]) ReadOrchard(r, n, &c->orchard);
  if (const YAML::Node n = root["settle"]) {
    sim::SettleConfig& k = c->world.settle;
    ReadFields(
        r, n, "settle",
        {Num("max_time", &k.max_time), Num("kinetic_energy", &k.kinetic_energy),
         Num("hold_time", &k.hold_time), Num("wind_force", &k.wind_force),
         Num("wind_time", &k.wind_time), Num("wind_until", &k.wind_until),
         Num("damping", &k.damping), Int("solver_iterations", &k.solver_iterations),
         Int("coarse_iterations", &k.coarse_iterations), Num("refine_energy", &k.refine_energy)});
  }
  if (const YAML::Node n = root["stereo"]) {
    sim::StereoRigConfig& k = c->rig.stereo;
    ReadFields(
        r, n, "stereo",
        {Vec("position", &k.position), Int("width", &k.width), Int("height", &k.height),
         Num("fx", &k.fx), Num("fy", &k.fy), Num("baseline", &k.baseline),
         Num("error_rotation_deg", &k.error_rotation_deg),
         Num("error_translation", &k.error_translation), Num("rgb_noise_std", &k.rgb_noise_std)},
        {"calibration"});
    if (const YAML::Node b = n["calibration"]) {
      sim::CalibrationTargetConfig& t = k.calibration;
      ReadFields(r, b, "stereo.calibration",
                 {Int("inner_cols", &t.inner_cols), Int("inner_rows", &t.inner_rows),
                  Num("square_m", &t.square_m), Int("poses", &t.poses),
                  Num("distance_m", &t.distance_m), Num("max_tilt_deg", &t.max_tilt_deg)});
    }
  }
  if (const YAML::Node n = root["rgbd"]) {
    sim::LitchiRgbdConfig& k = c->rig.rgbd;
    ReadFields(r, n, "rgbd",
               {Vec("position", &k.position), Int("width", &k.width), Int("height", &k.height),
                Num("hfov_deg", &k.hfov_deg), Num("rgb_noise_std", &k.rgb_noise_std)},
               {"depth"});
    if (const YAML::Node d = n["depth"]) ReadDepth(r, d, "rgbd.depth", &k.depth);
  }
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->rig.lighting);
  if (const YAML::Node n = root["render"]) ReadRender(r, n, &c->rig.gl_backend);
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["picking"]) ReadPicking(r, n, c);
  if (const YAML::Node n = root["preposition"]) ReadPreposition(r, n, &c->preposition);
  if (const YAML::Node n = root["fruit_track"]) ReadFruitTrack(r, n, &c->fruit_track);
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
  try {
    const perception::OnnxDetector probe(d.onnx);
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
  YAML::Node root = ParseYamlFile(path, "scene file");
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
  config.rig.assets_dir = AssetsDir(options, BaseDirOf(path), assets_dir);
  ResolveModelPath(reader, BaseDirOf(path), "preposition.detector.model", "",
                   &config.preposition.detector.onnx.model);
  ResolveModelPath(reader, BaseDirOf(path), "picking.segmenter.model", "",
                   &config.picking.segmenter.net.model);
  ResolveModelPath(reader, BaseDirOf(path), "fruit_track.detector.model", "",
                   &config.fruit_track.detector.onnx.model);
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
    try {
      const perception::OnnxSegmenter probe(config.picking.segmenter);
    } catch (const InputError& e) {
      reader.Fail(key, reader.LineFor(key),
                  reader.Overridden(key) ? e.message()
                                         : config.picking.segmenter.net.model + ": " + e.message());
    }
  }
  return config;
}

}  // namespace silbench::experiments
