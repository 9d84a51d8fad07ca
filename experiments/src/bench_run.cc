#include "silbench/experiments/bench_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "silbench/core/random.h"
#include "silbench/perception/classical_detector.h"
#include "silbench/perception/linear_assignment.h"

namespace silbench::experiments {
namespace {

using perception::Box;

constexpr std::uint64_t kDeviceStream = 0x64657669;  // "devi"

perception::ClassicalDetectorConfig DetectorConfigFor(const sim::SceneConfig& c) {
  const sim::DetectorSettings& s = c.perception.detector;
  perception::ClassicalDetectorConfig d;
  d.hue_min = s.hue_min;
  d.hue_max = s.hue_max;
  d.sat_min = s.sat_min;
  d.sat_max = s.sat_max;
  d.val_min = s.val_min;
  d.val_max = s.val_max;
  d.open_px = s.open_px;
  d.close_px = s.close_px;
  d.min_area_px = s.min_area_px;
  d.max_area_fraction = s.max_area_fraction;
  d.min_aspect = s.min_aspect;
  d.max_aspect = s.max_aspect;
  d.min_score = s.min_score;
  d.depth_gating = s.depth_gating;
  d.min_depth = s.min_depth;
  d.max_depth = s.max_depth;
  return d;
}

// Pulses [rise, fall] of a sequence of edges; an open pulse closes at `end`.
std::vector<std::pair<SimTime, SimTime>> Pulses(const std::vector<SignalEdgeRow>& edges,
                                                SimTime end) {
  std::vector<std::pair<SimTime, SimTime>> out;
  SimTime rise = -1;
  for (const SignalEdgeRow& e : edges) {
    if (e.high && rise < 0) rise = e.t;
    if (!e.high && rise >= 0) {
      out.emplace_back(rise, e.t);
      rise = -1;
    }
  }
  if (rise >= 0) out.emplace_back(rise, end);
  return out;
}

struct Stats {
  double mean = 0.0, std = 0.0;
};
Stats MeanStd(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// One pass of the bench: frames until every scheduled target has passed (or the time cap).
BenchRunResult Simulate(const sim::SceneConfig& config, const FrameCallback& on_frame,
                        const std::function<void()>& on_any_frame, bool progress,
                        const char* label) {
  BenchRunResult r;
  sim::TubeBenchRig rig(config);
  const perception::ClassicalDetector detector(DetectorConfigFor(config));
  perception::ByteTracker tracker(TrackerConfigFor(config));
  const perception::TriggerLine line = TriggerLineFor(config);
  perception::PtaTrigger pta(line);
  const bool kalman_box = config.perception.trigger.box == "kalman";
  const sim::DeviceSettings& dev = config.perception.device;
  std::mt19937_64 device_rng(StreamSeed(config.seed, kDeviceStream));
  std::uniform_real_distribution<double> jitter(-0.5 * dev.jitter_ms, 0.5 * dev.jitter_ms);

  const std::vector<sim::TargetSpec> schedule = sim::ResolveTargets(config);
  // Time cap: every tube can have crossed the section and left it.
  double last_x = 0.0;
  for (const sim::TargetSpec& s : schedule) last_x = std::min(last_x, s.x);
  const double v = std::max(config.belt.speed, 0.02);
  const SimTime cap =
      SecondsToSimTime(config.belt.ramp_time + (std::abs(last_x) + config.belt.length) / v +
                       config.camera.first_frame_time + 5.0);

  // Per-target association: target id -> (track id -> frames matched), last matched track.
  std::map<int, std::map<int, int>> assoc;
  std::map<int, int> last_track;
  std::map<int, int> switches;
  bool pta_high = false;
  const auto wall0 = std::chrono::steady_clock::now();
  r.start = rig.FrameTime(0);
  while (true) {
    const sim::RigFrame f = rig.NextFrame();
    const SimTime t = f.sensor.t_capture;
    ++r.summary.frames;
    r.encoder.emplace_back(t, f.sensor.belt_speed_encoder_mps);
    const double processing_ms = dev.latency_ms + (dev.jitter_ms > 0.0 ? jitter(device_rng) : 0.0);
    const bool dropped = processing_ms > dev.budget_ms;
    std::vector<perception::Detection> dets;
    std::vector<perception::Track> tracks;
    if (dropped) {
      ++r.summary.frames_dropped;
      r.frames.push_back({f.sensor.index, t, false, -1});
    } else {
      const auto perception0 = std::chrono::steady_clock::now();
      dets = detector.Detect(f.sensor);
      tracks = tracker.Update(dets, t);
      std::vector<perception::TrackBox> boxes;
      for (const perception::Track& tr : tracks) {
        boxes.push_back({tr.id, kalman_box ? tr.kalman_box : tr.detection_box});
      }
      const SimTime t_event = t + static_cast<SimTime>(std::llround(processing_ms * 1e6));
      r.frames.push_back({f.sensor.index, t, true, t_event});
      const perception::PtaOutput out = pta.Update(boxes, t_event);
      r.triggers.insert(r.triggers.end(), out.triggers.begin(), out.triggers.end());
      r.pta_track_edges.insert(r.pta_track_edges.end(), out.edges.begin(), out.edges.end());
      if (out.signal != pta_high) {
        r.pta.push_back({t_event, out.signal});
        pta_high = out.signal;
      }
      r.timing.perception_s +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - perception0).count();
      for (const perception::Detection& d : dets) r.detections.push_back({f.sensor.index, t, d});
      for (const perception::Track& tr : tracks) r.tracks.push_back({f.sensor.index, t, tr});

      // Ground-truth association (scoring only): tracks to visible targets by IoU >= 0.5.
      std::vector<std::vector<double>> cost;
      std::vector<int> gt_ids;
      for (const sim::ObjectTruth& o : f.truth.objects) {
        const Box g{o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]};
        std::vector<double> row;
        for (const perception::Track& tr : tracks)
          row.push_back(1.0 - perception::IoU(g, tr.kalman_box));
        cost.push_back(row);
        gt_ids.push_back(o.id);
      }
      const perception::Assignment a =
          perception::SolveAssignment(cost, static_cast<int>(tracks.size()), 0.5);
      for (const auto& [gi, ti] : a.matches) {
        const int gid = gt_ids[static_cast<std::size_t>(gi)];
        const int tid = tracks[static_cast<std::size_t>(ti)].id;
        ++assoc[gid][tid];
        auto it = last_track.find(gid);
        if (it != last_track.end() && it->second != tid) ++switches[gid];
        last_track[gid] = tid;
      }
    }
    if (on_any_frame) on_any_frame();
    if (on_frame) {
      FrameView view{&f, dropped, &dets, &tracks, &line, pta_high};
      on_frame(view);
    }
    if (progress && r.summary.frames % 30 == 0) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      int passed = 0;
      for (const sim::TargetTruth& gt : rig.world().targets()) passed += gt.trail_cross_time >= 0;
      std::fprintf(stderr, "\r%s: t = %.1f s, %d/%zu targets passed, %.0f frames/s   ", label,
                   SimTimeToSeconds(t), passed, schedule.size(),
                   r.summary.frames / std::max(wall, 1e-9));
      std::fflush(stderr);
    }
    // Done when every target has crossed the beams (or left the belt) and 1 s has passed since.
    bool done = true;
    SimTime last_cross = 0;
    for (const sim::TargetTruth& gt : rig.world().targets()) {
      if (gt.trail_cross_time >= 0) {
        last_cross = std::max(last_cross, gt.trail_cross_time);
      } else if (gt.fate == "pending" || gt.fate == "on_belt") {
        done = false;
      }
    }
    if ((done && t > last_cross + kNsPerSecond) || t > cap) break;
  }
  if (progress) std::fprintf(stderr, "\n");
  r.renderer = rig.RendererDescription();
  r.timing.physics_s = rig.timing().physics_s;
  r.timing.render_s = rig.timing().render_s;
  r.end = rig.world().time();
  for (const sim::LaserEdge& e : rig.world().laser_edges()) {
    if (e.t <= r.end) r.laser.push_back({e.t, e.high});
  }

  // Per-target records.
  const auto laser_pulses = Pulses(r.laser, r.end);
  std::map<int, std::vector<SignalEdgeRow>> track_edges;
  for (const perception::SignalEdge& e : r.pta_track_edges)
    track_edges[e.track_id].push_back({e.t, e.track_high});
  std::map<int, SimTime> trigger_of_track;
  for (const perception::TriggerEvent& e : r.triggers) trigger_of_track.emplace(e.track_id, e.t);
  std::map<int, int> target_of_track;
  for (const sim::TargetTruth& gt : rig.world().targets()) {
    TargetRecord rec;
    rec.id = gt.id;
    rec.diameter_m = gt.diameter;
    rec.passed = gt.lead_cross_time >= 0;
    rec.id_switches = switches[gt.id];
    int best = 0;
    for (const auto& [tid, n] : assoc[gt.id]) {
      if (n > best) {
        best = n;
        rec.track_id = tid;
      }
    }
    if (rec.track_id >= 0) target_of_track[rec.track_id] = gt.id;
    if (rec.passed) {
      const SimTime lo = gt.lead_cross_time - 2'000'000;
      const SimTime hi =
          (gt.trail_cross_time >= 0 ? gt.trail_cross_time : gt.lead_cross_time) + 20'000'000;
      for (const auto& [rise, fall] : laser_pulses) {
        if (rise >= lo && rise <= hi) {
          rec.laser_rise = rise;
          rec.laser_fall = fall;
          break;
        }
      }
    }
    // The target's PTA pulse: its track's first rise to its last fall.
    for (const auto& [tid, n] : assoc[gt.id]) {
      (void)n;
      if (tid != rec.track_id) continue;
      const auto pulses = Pulses(track_edges[tid], r.end);
      if (!pulses.empty()) {
        rec.pta_rise = pulses.front().first;
        rec.pta_fall = pulses.back().second;
      }
      auto trig = trigger_of_track.find(tid);
      if (trig != trigger_of_track.end()) {
        rec.triggered = true;
        rec.trigger_time = trig->second;
      }
    }
    if (rec.laser_rise >= 0) {
      auto enc = std::upper_bound(r.encoder.begin(), r.encoder.end(),
                                  std::make_pair(rec.laser_rise, 1e300));
      rec.v_mps = enc == r.encoder.begin() ? 0.0 : std::prev(enc)->second;
    }
    rec.measured = rec.laser_rise >= 0 && rec.pta_rise >= 0 && rec.v_mps > 0.0;
    if (rec.measured) {
      rec.l1_m = rec.v_mps * SimTimeToSeconds(rec.laser_fall - rec.laser_rise);
      rec.l2_m = rec.v_mps * SimTimeToSeconds(rec.pta_fall - rec.pta_rise);
      rec.err_m = 0.5 * std::abs(rec.l1_m - rec.l2_m);
      rec.t_s = rec.err_m / rec.v_mps;
    }
    r.targets.push_back(rec);
  }
  for (const perception::TriggerEvent& e : r.triggers) {
    if (!target_of_track.count(e.track_id)) ++r.summary.false_triggers;
  }
  return r;
}

}  // namespace

perception::ByteTrackConfig TrackerConfigFor(const sim::SceneConfig& c) {
  const sim::TrackerSettings& s = c.perception.tracker;
  perception::ByteTrackConfig t;
  t.track_thresh = s.track_thresh;
  t.low_thresh = s.low_thresh;
  t.new_track_thresh = s.new_track_thresh;
  t.match_thresh = s.match_thresh;
  t.second_match_thresh = s.second_match_thresh;
  t.unconfirmed_match_thresh = s.unconfirmed_match_thresh;
  t.track_buffer = s.track_buffer;
  t.fuse_score = s.fuse_score;
  t.frame_rate = c.camera.fps;
  return t;
}

perception::TriggerLine TriggerLineFor(const sim::SceneConfig& c) {
  const std::vector<double>& l = c.perception.trigger.line;
  if (l.size() == 4) return {Eigen::Vector2d(l[0], l[1]), Eigen::Vector2d(l[2], l[3])};
  return perception::CentreVerticalLine(c.camera.width, c.camera.height);
}

BenchRunResult RunBench(const sim::SceneConfig& config, const BenchRunOptions& options) {
  // Calibration passes at the known speed: the mean PTA-minus-laser rising-edge offset.
  double latency_s = 0.0;
  int calibration_targets = 0;
  const sim::CalibrationSettings& cal = config.perception.calibration;
  BenchRunResult calib;
  if (cal.passes > 0) {
    sim::SceneConfig c = config;
    c.belt.speed = cal.speed;
    c.targets.list.clear();
    c.targets.count = cal.passes;
    calib = Simulate(c, {}, options.on_any_frame, options.progress, "calibration");
    std::vector<double> offsets;
    for (const TargetRecord& t : calib.targets) {
      if (t.measured) offsets.push_back(SimTimeToSeconds(t.pta_rise - t.laser_rise));
    }
    latency_s = MeanStd(offsets).mean;
    calibration_targets = static_cast<int>(offsets.size());
  }

  BenchRunResult r =
      Simulate(config, options.on_frame, options.on_any_frame, options.progress, "run");
  r.timing.physics_s += calib.timing.physics_s;
  r.timing.render_s += calib.timing.render_s;
  r.timing.perception_s += calib.timing.perception_s;
  RunSummary& s = r.summary;
  s.seed = config.seed;
  s.calibration_latency_s = latency_s;
  s.calibration_targets = calibration_targets;
  std::vector<double> errs, ts, offsets;
  for (TargetRecord& t : r.targets) {
    if (!t.passed) continue;
    ++s.total;
    s.triggered += t.triggered;
    s.id_switches += t.id_switches;
    if (!t.measured) continue;
    ++s.measured;
    const double laser_centre = 0.5 * SimTimeToSeconds(t.laser_rise + t.laser_fall);
    const double pta_centre = 0.5 * SimTimeToSeconds(t.pta_rise + t.pta_fall);
    t.centre_offset_m = t.v_mps * (pta_centre - latency_s - laser_centre);
    errs.push_back(t.err_m);
    ts.push_back(t.t_s);
    offsets.push_back(t.centre_offset_m);
  }
  s.ptrig = s.total > 0 ? static_cast<double>(s.triggered) / s.total : 0.0;
  const Stats e = MeanStd(errs), tt = MeanStd(ts), o = MeanStd(offsets);
  s.err_mean_m = e.mean;
  s.err_std_m = e.std;
  s.t_mean_s = tt.mean;
  s.t_std_s = tt.std;
  s.centre_offset_mean_m = o.mean;
  s.centre_offset_std_m = o.std;
  return r;
}

}  // namespace silbench::experiments
