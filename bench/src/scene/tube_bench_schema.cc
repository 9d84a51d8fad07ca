// The tube trigger bench's scene schema: physics, belt, encoder, targets, beam_sensor, camera,
// scenery and perception (detector, tracker, trigger, device, calibration, external), one field
// table per section. Private to the scene loader (scene_loader.cc reads the shared sections).
#include "error_source_schema.h"
#include "scene_schema.h"
#include "yaml_reader.h"

namespace silbench::bench::scene_schema {
namespace {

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
         Num("texture_tile", &b.texture_tile), Variant("texture_variant", &b.texture_variant)});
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
                Text("asset", &t.asset), Variant("texture_variant", &t.texture_variant)},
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

// camera.motion_blur: integrate, fast, or true (the default method) / false (off).
Field BlurField(sim::CameraConfig* k) {
  return {"motion_blur", [k](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m["motion_blur"];
            if (!n) return;
            const std::string key = YamlReader::Join(p, "motion_blur");
            using M = sim::CameraConfig::BlurMethod;
            const std::string word = n.IsScalar() ? n.Scalar() : "";
            if (word == "integrate" || word == "fast") {
              k->motion_blur = true;
              k->blur_method = word == "fast" ? M::kFast : M::kIntegrate;
              return;
            }
            bool on = false;
            if (!n.IsScalar() || !YAML::convert<bool>::decode(n, on)) {
              r.Fail(key, YamlReader::LineOf(n),
                     "must be one of integrate, fast, true, false, got '" + word + "'");
            }
            k->motion_blur = on;
          }};
}

void ReadCamera(YamlReader& r, const YAML::Node& n, sim::CameraConfig* k) {
  ReadFields(
      r, n, "camera",
      {Vec("position", &k->position), Vec("look_at", &k->look_at), Vec("up", &k->up),
       Int("width", &k->width), Int("height", &k->height), Num("hfov_deg", &k->hfov_deg),
       Num("fps", &k->fps), Num("first_frame_time", &k->first_frame_time),
       ExposureModeField(&k->exposure_mode), Num("exposure_ms", &k->exposure_ms),
       Num("gain", &k->gain), Flag("lens_distortion", &k->lens_distortion),
       Coefficients("distortion", &k->distortion), BlurField(k),
       Int("blur_subframes", &k->blur_subframes), Num("blur_max_step_px", &k->blur_max_step_px),
       Num("rgb_noise_std", &k->rgb_noise_std), Num("near", &k->near), Num("far", &k->far)},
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

}  // namespace

void ReadTubeScene(YamlReader& r, const YAML::Node& root, TubeBenchConfig* c,
                   std::string* assets_dir) {
  r.ExpectMap(root, "",
              {"seed", "assets_dir", "physics", "belt", "encoder", "targets", "beam_sensor",
               "camera", "lighting", "scenery", "render", "perception", "scoring", "dataset"});
  ReadSeed(r, root, &c->seed);
  r.String(root, "", "assets_dir", assets_dir);
  ReadWorld(r, root, &c->rig.world);
  if (const YAML::Node n = root["camera"]) ReadCamera(r, n, &c->rig.camera);
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->rig.lighting);
  if (const YAML::Node n = root["render"]) ReadRender(r, n, &c->rig.gl_backend);
  if (const YAML::Node n = root["scoring"]) {
    ReadFields(r, n, "scoring",
               {Num("min_visible_fraction", &c->scoring.min_visible_fraction),
                Int("min_visible_pixels", &c->scoring.min_visible_pixels)});
  }
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["perception"]) ReadPerception(r, n, c);
  if (const YAML::Node n = root["scenery"]) {
    sim::SceneryConfig& s = c->rig.scenery;
    ReadFields(r, n, "scenery",
               {Flag("floor", &s.floor), Vec("floor_color", &s.floor_color), Flag("wall", &s.wall),
                Num("wall_y", &s.wall_y), Vec("wall_color", &s.wall_color),
                Text("box_asset", &s.box_asset), Variant("texture_variant", &s.texture_variant),
                Props("props", &s.props, false)});
  }
}

}  // namespace silbench::bench::scene_schema
