#include "silbench/experiments/loop/bench_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "silbench/experiments/loop/edge_device.h"
#include "silbench/experiments/loop/truth_association.h"
#include "silbench/experiments/metrics/tracking_metrics.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::experiments {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// When a pass is over: every tube has crossed the beams (or left the belt) and a second has
// passed since, or a time cap by which every tube can have crossed the section and left it.
class PassEnd {
 public:
  PassEnd(const TubeBenchConfig& config, const std::vector<sim::TargetSpec>& schedule) {
    double last_x = 0.0;
    for (const sim::TargetSpec& s : schedule) last_x = std::min(last_x, s.x);
    const sim::BeltConfig& belt = config.rig.world.belt;
    const double v = std::max(belt.speed, 0.02);
    cap_ = SecondsToSimTime(belt.ramp_time + (std::abs(last_x) + belt.length) / v +
                            config.rig.camera.first_frame_time + 5.0);
  }

  bool Reached(const sim::BenchWorld& world, SimTime t) const {
    bool done = true;
    SimTime last_cross = 0;
    for (const sim::TargetTruth& gt : world.targets()) {
      if (gt.trail_cross_time >= 0) {
        last_cross = std::max(last_cross, gt.trail_cross_time);
      } else if (gt.fate == sim::TargetFate::kPending || gt.fate == sim::TargetFate::kOnBelt) {
        done = false;
      }
    }
    return (done && t > last_cross + kNsPerSecond) || t > cap_;
  }

 private:
  SimTime cap_ = 0;
};

void PrintProgress(const char* label, SimTime t, const sim::BenchWorld& world,
                   std::size_t scheduled, std::int64_t frames, double wall_s) {
  int passed = 0;
  for (const sim::TargetTruth& gt : world.targets()) passed += gt.trail_cross_time >= 0;
  std::fprintf(stderr, "\r%s: t = %.1f s, %d/%zu targets passed, %.0f frames/s   ", label,
               SimTimeToSeconds(t), passed, scheduled, frames / std::max(wall_s, 1e-9));
  std::fflush(stderr);
}

// Keeps what the device put out for one processed frame.
void Record(const sim::RigFrame& f, SimTime t_event, const perception::PipelineOutput& out,
            bool* pta_high, BenchRunResult* r) {
  const std::int64_t index = f.sensor.index;
  const SimTime t = f.sensor.t_capture;
  r->frames.push_back({index, t, true, t_event});
  r->triggers.insert(r->triggers.end(), out.pta.triggers.begin(), out.pta.triggers.end());
  r->pta_track_edges.insert(r->pta_track_edges.end(), out.pta.edges.begin(), out.pta.edges.end());
  if (out.pta.signal != *pta_high) {
    r->pta.push_back({t_event, out.pta.signal});
    *pta_high = out.pta.signal;
  }
  for (const perception::Detection& d : out.detections) r->detections.push_back({index, t, d});
  for (const perception::Track& tr : out.tracks) r->tracks.push_back({index, t, tr});
}

// One processed frame as MOTChallenge scores it (1-based frame numbers): the targets in view
// (those too little visible to label, by the dataset's thresholds, are distractors) and the
// tracks' Kalman boxes.
void RecordMot(std::int64_t index, const sim::FrameTruth& truth,
               const std::vector<perception::Track>& tracks, const DatasetConfig& labels,
               BenchRunResult* r) {
  std::vector<MotBox>& gt = r->mot_truth[index + 1];
  for (const sim::ObjectTruth& o : truth.objects) {
    MotBox b;
    b.id = o.id;
    b.box = {o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]};
    b.distractor = o.visible_fraction < labels.min_visible_fraction ||
                   o.visible_pixels < labels.min_visible_pixels;
    b.visibility = o.visible_fraction;
    gt.push_back(b);
  }
  std::vector<MotBox>& out = r->mot_tracks[index + 1];
  for (const perception::Track& t : tracks) {
    MotBox b;
    b.id = t.id;
    b.box = t.kalman_box;
    b.score = t.score;
    out.push_back(b);
  }
}

void SummariseTracking(const BenchRunResult& r, RunSummary* s) {
  const TrackingMetrics m = EvaluateTracking(MotSequenceOf(r.mot_truth, r.mot_tracks));
  s->mota = m.mota;
  s->motp = m.motp;
  s->idf1 = m.idf1;
  s->hota = m.hota;
  s->deta = m.deta;
  s->assa = m.assa;
  s->loca = m.loca;
  s->mot_idsw = m.counts.idsw;
}

// One pass of the bench: frames until every scheduled target has passed (or the time cap); the
// records of the targets, scored.
BenchRunResult Simulate(const TubeBenchConfig& config,
                        const std::shared_ptr<perception::Detector>& detector,
                        const FrameCallback& on_frame, const std::function<void()>& on_any_frame,
                        bool progress, const char* label) {
  BenchRunResult r;
  sim::TubeBenchRig rig(config.rig, config.seed);
  EdgeDevice device(config.device, config.seed);
  perception::TriggerPipeline pipeline(config.pipeline, PipelineCameraOf(config.rig.camera),
                                       detector, config.seed);
  TrackTruthAssociator association;
  const std::vector<sim::TargetSpec> schedule = sim::ResolveTargets(config.rig.world, config.seed);
  const PassEnd pass_end(config, schedule);

  bool pta_high = false;
  const auto wall0 = Clock::now();
  r.start = rig.FrameTime(0);
  while (true) {
    const sim::RigFrame f = rig.NextFrame();
    const SimTime t = f.sensor.t_capture;
    ++r.summary.frames;
    r.encoder.emplace_back(t, f.sensor.belt_speed_encoder_mps);
    const DeviceSlot slot = device.Schedule(t);
    perception::PipelineOutput out;
    if (!slot.processed) {
      ++r.summary.frames_dropped;
      r.frames.push_back({f.sensor.index, t, false, -1});
    } else {
      const auto perception0 = Clock::now();
      out = pipeline.Process(f.sensor, slot.t_event);
      r.timing.perception_s += Since(perception0);
      Record(f, slot.t_event, out, &pta_high, &r);
      association.Observe(f.truth, out.tracks);
      RecordMot(f.sensor.index, f.truth, out.tracks, config.dataset, &r);
    }
    if (on_any_frame) on_any_frame();
    if (on_frame) {
      on_frame(
          FrameView{&f, !slot.processed, &out.detections, &out.tracks, &pipeline.line(), pta_high});
    }
    if (progress && r.summary.frames % 30 == 0) {
      PrintProgress(label, t, rig.world(), schedule.size(), r.summary.frames, Since(wall0));
    }
    if (pass_end.Reached(rig.world(), t)) break;
  }
  if (progress) std::fprintf(stderr, "\n");
  r.renderer = rig.RendererDescription();
  r.timing.physics_s = rig.timing().physics_s;
  r.timing.render_s = rig.timing().render_s;
  r.end = rig.world().time();
  for (const sim::LaserEdge& e : rig.world().laser_edges()) {
    if (e.t <= r.end) r.laser.push_back({e.t, e.high});
  }
  const PassSignals signals{r.laser, r.triggers, r.pta_track_edges, r.encoder, r.end};
  r.targets = ScoreTargets(rig.world().targets(), signals, association, &r.summary.false_triggers);
  SummariseTracking(r, &r.summary);
  return r;
}

}  // namespace

BenchRunResult RunBench(const TubeBenchConfig& config, const BenchRunOptions& options) {
  // One detector (one loaded model) for the calibration passes and the measured run; the
  // tracker and the PTA start afresh in each pass. The calibration config changes only belt
  // speed and targets, never perception.
  const std::shared_ptr<perception::Detector> detector =
      perception::MakeDetector(config.pipeline.detector);
  // Calibration passes at the known speed: the mean PTA-minus-laser rising-edge offset.
  std::pair<double, int> latency{0.0, 0};
  BenchRunResult calib;
  if (config.calibration.passes > 0) {
    TubeBenchConfig c = config;
    c.rig.world.belt.speed = config.calibration.speed;
    c.rig.world.targets.list.clear();
    c.rig.world.targets.count = config.calibration.passes;
    calib = Simulate(c, detector, {}, options.on_any_frame, options.progress, "calibration");
    latency = CalibratedLatency(calib.targets);
  }

  BenchRunResult r =
      Simulate(config, detector, options.on_frame, options.on_any_frame, options.progress, "run");
  r.timing.physics_s += calib.timing.physics_s;
  r.timing.render_s += calib.timing.render_s;
  r.timing.perception_s += calib.timing.perception_s;
  r.summary.seed = config.seed;
  r.summary.calibration_targets = latency.second;
  Summarise(latency.first, &r.targets, &r.summary);
  return r;
}

}  // namespace silbench::experiments
