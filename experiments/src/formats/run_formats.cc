// The files of one closed-loop run (`silbench run`), numbers written exactly where a replay
// reads them back.
#include "silbench/experiments/formats/run_formats.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace silbench::experiments {
namespace {

bool StateAt(const std::vector<bench::SignalEdgeRow>& edges, std::size_t* cursor, SimTime t,
             bool state) {
  while (*cursor < edges.size() && edges[*cursor].t <= t) state = edges[(*cursor)++].high;
  return state;
}

// An external client's wall time per frame: frames, mean and percentiles (ms; host-dependent).
nlohmann::ordered_json WallStats(std::vector<double> ms) {
  nlohmann::ordered_json j;
  j["frames"] = ms.size();
  if (ms.empty()) return j;
  std::sort(ms.begin(), ms.end());
  double sum = 0.0;
  for (double v : ms) sum += v;
  const auto at = [&](double p) { return ms[static_cast<std::size_t>(p * (ms.size() - 1) + 0.5)]; };
  j["mean"] = sum / static_cast<double>(ms.size());
  j["p50"] = at(0.5);
  j["p99"] = at(0.99);
  j["max"] = ms.back();
  return j;
}

}  // namespace

std::string SummaryJson(const bench::BenchRunResult& r, const bench::TubeBenchConfig& c) {
  const bench::RunSummary& s = r.summary;
  nlohmann::ordered_json j;
  j["scene"] = c.source_file;
  j["seed"] = s.seed;
  j["diameter_m"] = c.rig.world.targets.list.empty() ? c.rig.world.targets.tube.diameter : 0.0;
  j["belt_speed_mps"] = c.rig.world.belt.speed;
  bench::VisitTriggerSummary(s, [&j](const char* name, auto value) { j[name] = value; });
  j["device_latency_ms"] = c.device.latency_ms;
  j["device_budget_ms"] = c.device.budget_ms;
  const bool external = c.pipeline.stack == perception::PerceptionStack::kExternal;
  j["stack"] = external ? r.stack : "builtin";
  if (external) {
    j["external_mode"] = perception::ExternalModeName(c.pipeline.external.mode);
    j["external_timing"] = perception::ExternalTimingName(c.pipeline.external.timing);
    j["external_wall_ms"] = WallStats(r.client_wall_ms);
  }
  j["detector"] = external ? r.stack : perception::DetectorLabel(c.pipeline.detector);
  // A stack that reports no tracks (events mode) has no tracking scores: null.
  for (const auto& [name, value] : bench::TrackingSummaryValues(s)) {
    j[name] = s.tracks_scored ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
  }
  return j.dump(2) + "\n";
}

std::string TargetsCsv(const bench::BenchRunResult& r) {
  std::ostringstream targets;
  targets << std::setprecision(9)
          << "id,diameter_m,passed,triggered,track_id,id_switches,laser_rise_ns,laser_fall_ns,pta_"
             "rise_ns,"
             "pta_fall_ns,trigger_ns,v_mps,l1_m,l2_m,err_m,t_s,centre_offset_m\n";
  for (const bench::TargetRecord& t : r.targets) {
    targets << t.id << ',' << t.diameter_m << ',' << t.passed << ',' << t.triggered << ','
            << t.track_id << ',' << t.id_switches << ',' << t.laser_rise << ',' << t.laser_fall
            << ',' << t.pta_rise << ',' << t.pta_fall << ',' << t.trigger_time << ',' << t.v_mps
            << ',' << t.l1_m << ',' << t.l2_m << ',' << t.err_m << ',' << t.t_s << ','
            << t.centre_offset_m << '\n';
  }
  return targets.str();
}

std::string TraceCsv(const bench::BenchRunResult& r, double rate_hz) {
  std::ostringstream trace;
  trace << std::setprecision(6) << "time_ns,laser,pta,belt_speed_mps\n";
  std::size_t li = 0, pi = 0, ei = 0;
  bool laser = false, pta = false;
  double speed = r.encoder.empty() ? 0.0 : r.encoder.front().second;
  for (std::int64_t k = 0;; ++k) {
    const SimTime t = r.start + TickTime(k, rate_hz);
    if (t > r.end) break;
    laser = StateAt(r.laser, &li, t, laser);
    pta = StateAt(r.pta, &pi, t, pta);
    while (ei < r.encoder.size() && r.encoder[ei].first <= t) speed = r.encoder[ei++].second;
    trace << t << ',' << laser << ',' << pta << ',' << speed << '\n';
  }
  return trace.str();
}

std::string ExactNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string TracksCsv(const std::vector<bench::TrackRow>& rows) {
  std::string s =
      "frame,time_ns,track_id,det_x0,det_y0,det_x1,det_y1,kf_x0,kf_y0,kf_x1,kf_y1,score,matched\n";
  for (const bench::TrackRow& row : rows) {
    const perception::Box& d = row.track.detection_box;
    const perception::Box& k = row.track.kalman_box;
    s += std::to_string(row.frame) + ',' + std::to_string(row.t) + ',' +
         std::to_string(row.track.id);
    for (double v : {d.x0, d.y0, d.x1, d.y1, k.x0, k.y0, k.x1, k.y1, row.track.score}) {
      s += ',' + ExactNumber(v);
    }
    s += row.track.matched_this_frame ? ",1\n" : ",0\n";
  }
  return s;
}

std::string DetectionsCsv(const std::vector<bench::DetectionRow>& rows) {
  std::string s = "frame,time_ns,x0,y0,x1,y1,score,class\n";
  for (const bench::DetectionRow& row : rows) {
    const perception::Box& b = row.detection.box;
    s += std::to_string(row.frame) + ',' + std::to_string(row.t);
    for (double v : {b.x0, b.y0, b.x1, b.y1, row.detection.score}) s += ',' + ExactNumber(v);
    s += ',' + std::to_string(row.detection.class_id) + '\n';
  }
  return s;
}

std::string FramesCsv(const std::vector<bench::DeviceFrameRow>& rows) {
  std::string s = "frame,time_ns,processed,event_time_ns\n";
  for (const bench::DeviceFrameRow& row : rows) {
    s += std::to_string(row.frame) + ',' + std::to_string(row.t) + ',' +
         (row.processed ? "1," + std::to_string(row.t_event) : std::string("0,")) + '\n';
  }
  return s;
}

std::string EventsCsv(const std::vector<perception::TriggerEvent>& triggers,
                      const std::vector<perception::SignalEdge>& edges) {
  std::string s = "time_ns,event,track_id,x_px,y_px\n";
  for (const perception::TriggerEvent& e : triggers) {
    s += std::to_string(e.t) + ",trigger," + std::to_string(e.track_id) + ',' +
         ExactNumber(e.crossing_px.x()) + ',' + ExactNumber(e.crossing_px.y()) + '\n';
  }
  for (const perception::SignalEdge& e : edges) {
    s += std::to_string(e.t) + (e.track_high ? ",rise," : ",fall,") + std::to_string(e.track_id) +
         ",,\n";
  }
  return s;
}

}  // namespace silbench::experiments

namespace silbench::experiments {
namespace {

template <typename Row>
std::string MotText(const bench::MotFrameBoxes& frames, Row row) {
  std::string out;
  for (const auto& [frame, boxes] : frames) {
    std::vector<const bench::MotBox*> sorted;
    for (const bench::MotBox& b : boxes) sorted.push_back(&b);
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const bench::MotBox* a, const bench::MotBox* b) { return a->id < b->id; });
    for (const bench::MotBox* b : sorted) {
      // No fixed row length: a huge box (1e300 px) is a long row, written whole.
      char buf[256];
      const int n = row(buf, sizeof buf, static_cast<long long>(frame), *b);
      if (n < 0) throw std::runtime_error("a MOTChallenge row could not be formatted");
      if (static_cast<std::size_t>(n) < sizeof buf) {
        out.append(buf, static_cast<std::size_t>(n));
      } else {
        std::string big(static_cast<std::size_t>(n) + 1, '\0');
        row(big.data(), big.size(), static_cast<long long>(frame), *b);
        out.append(big.data(), static_cast<std::size_t>(n));
      }
    }
  }
  return out;
}

}  // namespace

std::string MotGroundTruthText(const bench::MotFrameBoxes& frames) {
  return MotText(frames, [](char* buf, std::size_t size, long long frame, const bench::MotBox& b) {
    return std::snprintf(buf, size, "%lld,%d,%.3f,%.3f,%.3f,%.3f,1,%d,%.4f\n", frame, b.id,
                         b.box.x0 + 1.0, b.box.y0 + 1.0, b.box.width(), b.box.height(),
                         b.distractor ? 8 : 1, b.visibility);
  });
}

std::string MotTrackerText(const bench::MotFrameBoxes& frames) {
  return MotText(frames, [](char* buf, std::size_t size, long long frame, const bench::MotBox& b) {
    return std::snprintf(buf, size, "%lld,%d,%.3f,%.3f,%.3f,%.3f,%.4f,-1,-1,-1\n", frame, b.id,
                         b.box.x0 + 1.0, b.box.y0 + 1.0, b.box.width(), b.box.height(), b.score);
  });
}

std::string MotSeqinfo(const std::string& name, double fps, std::int64_t length, int width,
                       int height) {
  std::ostringstream o;
  o << "[Sequence]\nname=" << name << "\nimDir=img1\nframeRate=" << fps << "\nseqLength=" << length
    << "\nimWidth=" << width << "\nimHeight=" << height << "\nimExt=.png\n";
  return o.str();
}

nlohmann::ordered_json TrackingMetricsJson(const bench::TrackingMetrics& m) {
  const bench::TrackingCounts& c = m.counts;
  nlohmann::ordered_json j;
  j["mota"] = m.mota;
  j["motp"] = m.motp;
  j["idf1"] = m.idf1;
  j["idp"] = m.idp;
  j["idr"] = m.idr;
  j["idsw"] = c.idsw;
  j["hota"] = m.hota;
  j["deta"] = m.deta;
  j["assa"] = m.assa;
  j["loca"] = m.loca;
  j["detre"] = m.detre;
  j["detpr"] = m.detpr;
  j["assre"] = m.assre;
  j["asspr"] = m.asspr;
  j["gt_dets"] = c.gt_dets;
  j["tracker_dets"] = c.tracker_dets;
  j["gt_ids"] = c.gt_ids;
  j["tracker_ids"] = c.tracker_ids;
  j["tp"] = c.clear_tp;
  j["fn"] = c.clear_fn;
  j["fp"] = c.clear_fp;
  j["mt"] = c.mt;
  j["pt"] = c.pt;
  j["ml"] = c.ml;
  j["frag"] = c.frag;
  return j;
}

}  // namespace silbench::experiments
