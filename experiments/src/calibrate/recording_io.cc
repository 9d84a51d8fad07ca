#include "calibrate/recording_io.h"

#include <nlohmann/json.hpp>

#include "silbench/core/errors.h"

namespace silbench::experiments {
namespace {

using json = nlohmann::json;
constexpr const char* kFormat = "silbench-recording-1";

// Compact rows: arrays in a fixed order rather than objects.
json FrameRow(const bench::RecordedFrame& f) {
  json dets = json::array();
  for (std::size_t i = 0; i < f.detected.detections.size(); ++i) {
    const perception::Detection& d = f.detected.detections[i];
    dets.push_back(
        {d.box.x0, d.box.y0, d.box.x1, d.box.y1, d.score, d.class_id, f.detected.blur_px.at(i)});
  }
  json objects = json::array();
  for (const sim::ObjectTruth& o : f.truth.objects) {
    objects.push_back({o.id, o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3],
                       o.visible_fraction, o.visible_pixels});
  }
  return {f.index,
          f.t,
          f.encoder_mps,
          f.processed,
          f.t_event,
          f.detected.t_capture,
          f.detected.width,
          f.detected.height,
          dets,
          objects};
}

bench::RecordedFrame ParseFrame(const json& j) {
  bench::RecordedFrame f;
  f.index = j.at(0).get<std::int64_t>();
  f.t = j.at(1).get<SimTime>();
  f.encoder_mps = j.at(2).get<double>();
  f.processed = j.at(3).get<bool>();
  f.t_event = j.at(4).get<SimTime>();
  f.detected.index = f.index;
  f.detected.t_capture = j.at(5).get<SimTime>();
  f.detected.width = j.at(6).get<int>();
  f.detected.height = j.at(7).get<int>();
  for (const json& d : j.at(8)) {
    perception::Detection det;
    det.box = {d.at(0).get<double>(), d.at(1).get<double>(), d.at(2).get<double>(),
               d.at(3).get<double>()};
    det.score = d.at(4).get<double>();
    det.class_id = d.at(5).get<int>();
    f.detected.detections.push_back(det);
    f.detected.blur_px.push_back(d.at(6).get<double>());
  }
  for (const json& o : j.at(9)) {
    sim::ObjectTruth t;
    t.id = o.at(0).get<int>();
    t.bbox_px = {o.at(1).get<double>(), o.at(2).get<double>(), o.at(3).get<double>(),
                 o.at(4).get<double>()};
    t.visible_fraction = o.at(5).get<double>();
    t.visible_pixels = o.at(6).get<int>();
    f.truth.objects.push_back(t);
  }
  return f;
}

json PassJson(const bench::PassRecording& p) {
  json frames = json::array();
  for (const bench::RecordedFrame& f : p.frames) frames.push_back(FrameRow(f));
  json targets = json::array();
  for (const sim::TargetTruth& t : p.targets) {
    targets.push_back({t.id, t.diameter, t.height, t.spawn_time, t.retire_time,
                       static_cast<int>(t.fate), t.lead_cross_time, t.trail_cross_time});
  }
  json laser = json::array();
  for (const bench::SignalEdgeRow& e : p.laser) laser.push_back({e.t, e.high});
  return {{"frames", frames}, {"targets", targets}, {"laser", laser},
          {"start", p.start}, {"end", p.end},       {"renderer", p.renderer}};
}

bench::PassRecording ParsePass(const json& j) {
  bench::PassRecording p;
  for (const json& f : j.at("frames")) p.frames.push_back(ParseFrame(f));
  for (const json& t : j.at("targets")) {
    sim::TargetTruth g;
    g.id = t.at(0).get<int>();
    g.diameter = t.at(1).get<double>();
    g.height = t.at(2).get<double>();
    g.spawn_time = t.at(3).get<SimTime>();
    g.retire_time = t.at(4).get<SimTime>();
    g.fate = static_cast<sim::TargetFate>(t.at(5).get<int>());
    g.lead_cross_time = t.at(6).get<SimTime>();
    g.trail_cross_time = t.at(7).get<SimTime>();
    p.targets.push_back(g);
  }
  for (const json& e : j.at("laser"))
    p.laser.push_back({e.at(0).get<SimTime>(), e.at(1).get<bool>()});
  p.start = j.at("start").get<SimTime>();
  p.end = j.at("end").get<SimTime>();
  p.renderer = j.at("renderer").get<std::string>();
  return p;
}

}  // namespace

std::string EncodeRecording(const bench::BenchRecording& r) {
  json j = {{"format", kFormat}, {"has_calibration", r.has_calibration}};
  if (r.has_calibration) j["calibration"] = PassJson(r.calibration);
  j["run"] = PassJson(r.run);
  const std::vector<std::uint8_t> bytes = json::to_cbor(j);
  return std::string(bytes.begin(), bytes.end());
}

bench::BenchRecording DecodeRecording(const std::string& bytes, const std::string& path) {
  try {
    const json j = json::from_cbor(bytes);
    if (j.value("format", std::string()) != kFormat) {
      throw InputError(path, "format", 0, std::string("not a ") + kFormat + " file");
    }
    bench::BenchRecording r;
    r.has_calibration = j.at("has_calibration").get<bool>();
    if (r.has_calibration) r.calibration = ParsePass(j.at("calibration"));
    r.run = ParsePass(j.at("run"));
    return r;
  } catch (const json::exception& e) {
    throw InputError(path, "", 0, std::string("a damaged recording: ") + e.what());
  }
}

}  // namespace silbench::experiments
