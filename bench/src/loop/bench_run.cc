#include "silbench/bench/loop/bench_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "silbench/bench/loop/edge_device.h"
#include "silbench/bench/loop/truth_association.h"
#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/io/progress_line.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::bench {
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

void PrintProgress(io::ProgressLine* line, const char* label, SimTime t,
                   const sim::BenchWorld& world, std::size_t scheduled, std::int64_t frames,
                   double wall_s) {
  int passed = 0;
  for (const sim::TargetTruth& gt : world.targets()) passed += gt.trail_cross_time >= 0;
  line->Print("%s: t = %.1f s, %d/%zu targets passed, %.0f frames/s", label, SimTimeToSeconds(t),
              passed, scheduled, frames / std::max(wall_s, 1e-9));
}

// Keeps what the device put out for one processed frame.
void Record(const RecordedFrame& f, const perception::PipelineOutput& out, bool* pta_high,
            BenchRunResult* r) {
  r->frames.push_back({f.index, f.t, true, f.t_event});
  r->triggers.insert(r->triggers.end(), out.pta.triggers.begin(), out.pta.triggers.end());
  r->pta_track_edges.insert(r->pta_track_edges.end(), out.pta.edges.begin(), out.pta.edges.end());
  if (out.pta.signal != *pta_high) {
    r->pta.push_back({f.t_event, out.pta.signal});
    *pta_high = out.pta.signal;
  }
  for (const perception::Detection& d : out.detections) r->detections.push_back({f.index, f.t, d});
  for (const perception::Track& tr : out.tracks) r->tracks.push_back({f.index, f.t, tr});
}

// One processed frame as MOTChallenge scores it (1-based frame numbers): the targets in view
// (those too little visible, by the scene's scoring thresholds, are distractors) and the tracks'
// Kalman boxes.
void RecordMot(std::int64_t index, const sim::FrameTruth& truth,
               const std::vector<perception::Track>& tracks, const DistractorThresholds& labels,
               BenchRunResult* r) {
  std::vector<MotBox>& gt = r->mot_truth[index + 1];
  for (const sim::ObjectTruth& o : truth.objects) {
    MotBox b;
    b.id = o.id;
    b.box = {o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]};
    b.distractor = labels.IsDistractor(o.visible_fraction, o.visible_pixels);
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

bool IsEventsStack(const perception::TriggerPipelineConfig& p) {
  return p.stack == perception::PerceptionStack::kExternal &&
         p.external.mode == perception::ExternalMode::kEvents;
}

// The loop from the device's decision on, frame by frame: the pipeline's decisions on the
// detector's output, the records of them, the truth association and the MOT boxes; then the
// pass's scores. The live loop and the replay both feed it, so they cannot disagree.
class PassLoop {
 public:
  PassLoop(const TubeBenchConfig& config, std::shared_ptr<perception::Detector> detector)
      : pipeline_(config.pipeline, PipelineCameraOf(config.rig.camera), std::move(detector),
                  config.seed),
        labels_(config.scoring),
        events_(IsEventsStack(config.pipeline)) {}

  perception::TriggerPipeline& pipeline() { return pipeline_; }

  perception::PipelineOutput Frame(const RecordedFrame& f) {
    ++r_.summary.frames;
    r_.encoder.emplace_back(f.t, f.encoder_mps);
    if (!f.processed) {
      ++r_.summary.frames_dropped;
      r_.frames.push_back({f.index, f.t, false, -1});
      return {};
    }
    if (events_) {
      perception::PipelineOutput out = EventsOutput(f);
      Record(f, out, &pta_high_, &r_);
      return out;
    }
    perception::PipelineOutput out = pipeline_.Decide(f.detected, f.t_event);
    Record(f, out, &pta_high_, &r_);
    association_.Observe(f.truth, out.tracks);
    RecordMot(f.index, f.truth, out.tracks, labels_, &r_);
    return out;
  }
  // What the loop had recorded before a fault (unscored).
  std::shared_ptr<BenchRunResult> Partial() const { return std::make_shared<BenchRunResult>(r_); }
  bool pta_high() const { return pta_high_; }

  // The pass's records, scored against the targets' truth and the laser's edges.
  BenchRunResult Finish(const PassRecording& pass) {
    r_.start = pass.start;
    r_.end = pass.end;
    r_.renderer = pass.renderer;
    r_.stack = pass.stack;
    r_.laser = pass.laser;
    const PassSignals signals{r_.laser,   r_.triggers, r_.pta_track_edges,
                              r_.encoder, r_.end,      r_.pta};
    if (events_) {
      r_.targets = ScoreTargetsBySignal(pass.targets, signals, &r_.summary.false_triggers);
      r_.summary.tracks_scored = false;
    } else {
      r_.targets = ScoreTargets(pass.targets, signals, association_, &r_.summary.false_triggers);
      SummariseTracking(r_, &r_.summary);
    }
    return std::move(r_);
  }

 private:
  perception::TriggerPipeline pipeline_;
  DistractorThresholds labels_;
  TrackTruthAssociator association_;
  BenchRunResult r_;
  bool pta_high_ = false;
  bool events_ = false;

  // An events-mode reply as the device's output: its triggers and its signal's change, stamped
  // with the frame's device time.
  perception::PipelineOutput EventsOutput(const RecordedFrame& f) const {
    perception::PipelineOutput out;
    out.pta.signal = f.dut.signal;
    for (const perception::DutTrigger& t : f.dut.triggers) {
      out.pta.triggers.push_back({f.t_event, t.id, Eigen::Vector2d(t.x, t.y)});
    }
    if (f.dut.signal != pta_high_)
      out.pta.edges.push_back({f.t_event, 0, f.dut.signal, f.dut.signal});
    return out;
  }
};

// The external stack of one pass (each pass starts its own client: its tracker starts afresh,
// as the built-in one does): the detector in detections mode, the client in events mode.
struct PassStack {
  std::shared_ptr<perception::ExternalDetector> detector;
  std::unique_ptr<perception::DutClient> events;
  bool measured = false;

  PassStack(const TubeBenchConfig& config, const char* label) {
    const perception::TriggerPipelineConfig& p = config.pipeline;
    if (p.stack != perception::PerceptionStack::kExternal) return;
    const sim::CameraConfig& cam = config.rig.camera;
    const perception::DutSession session{label, cam.fps, p.trigger.LineFor(cam.width, cam.height)};
    if (IsEventsStack(p)) {
      events = std::make_unique<perception::DutClient>(p.external, session);
    } else {
      detector = std::make_shared<perception::ExternalDetector>(p.external, session);
    }
    measured = p.external.timing == perception::ExternalTiming::kMeasured;
  }
  std::string Name() const {
    if (detector) return detector->Name();
    return events ? "external:" + events->name() : "builtin";
  }
  // The frame through the device under test: the pipeline's detector stage (built-in, or the
  // external client in detections mode) or the events-mode client; the client's wall time.
  double Run(perception::TriggerPipeline& pipeline, const SensorFrame& frame, RecordedFrame* rf) {
    if (events) {
      rf->dut = events->Exchange(frame);
      walls_ms.push_back(rf->dut.wall_ms);
      return rf->dut.wall_ms;
    }
    rf->detected = pipeline.Detect(frame);
    if (!detector) return 0.0;
    walls_ms.push_back(detector->last_wall_ms());
    return detector->last_wall_ms();
  }
  std::vector<double> walls_ms;  // per exchanged frame
};

// A replay has the detector's recorded output, not pixels.
class RecordedDetector final : public perception::Detector {
 public:
  std::vector<perception::Detection> Detect(const SensorFrame&) const override {
    throw std::logic_error("a replayed pass has no frames to detect in");
  }
  std::string Name() const override { return "recorded"; }
};

// One pass of the bench: frames until every scheduled target has passed (or the time cap); the
// records of the targets, scored. With `recording`, keeps what a replay needs.
BenchRunResult Simulate(const TubeBenchConfig& config,
                        const std::shared_ptr<perception::Detector>& detector,
                        const FrameCallback& on_frame, const std::function<void()>& on_any_frame,
                        bool progress, const char* label, PassRecording* recording) {
  sim::TubeBenchRig rig(config.rig, config.seed);
  EdgeDevice device(config.device, config.seed);
  PassStack stack(config, label);
  PassLoop loop(config, stack.detector ? stack.detector : detector);
  const std::vector<sim::TargetSpec> schedule = sim::ResolveTargets(config.rig.world, config.seed);
  const PassEnd pass_end(config, schedule);

  PassRecording pass;
  double perception_s = 0.0;
  std::int64_t frames = 0;
  const auto wall0 = Clock::now();
  io::ProgressLine line(progress);
  pass.start = rig.FrameTime(0);
  while (true) {
    const sim::RigFrame f = rig.NextFrame();
    const SimTime t = f.sensor.t_capture;
    DeviceSlot slot = stack.measured ? DeviceSlot{device.Idle(t), -1} : device.Schedule(t);
    RecordedFrame rf;
    rf.index = f.sensor.index;
    rf.t = t;
    rf.encoder_mps = f.sensor.belt_speed_encoder_mps;
    const auto perception0 = Clock::now();
    if (slot.processed) {
      double wall_ms = 0.0;
      try {
        wall_ms = stack.Run(loop.pipeline(), f.sensor, &rf);
      } catch (const perception::DutError& e) {
        line.End();
        throw IncompleteRun(e.what(), loop.Partial());
      }
      if (stack.measured) slot.t_event = device.Complete(t, wall_ms);
      rf.truth.objects = f.truth.objects;
    }
    rf.processed = slot.processed;
    rf.t_event = slot.t_event;
    perception::PipelineOutput out = loop.Frame(rf);
    if (slot.processed) perception_s += Since(perception0);
    if (recording) recording->frames.push_back(std::move(rf));
    ++frames;
    if (on_any_frame) on_any_frame();
    if (on_frame) {
      on_frame(FrameView{&f, !slot.processed, &out.detections, &out.tracks, &loop.pipeline().line(),
                         loop.pta_high()});
    }
    if (progress && frames % 30 == 0) {
      PrintProgress(&line, label, t, rig.world(), schedule.size(), frames, Since(wall0));
    }
    if (pass_end.Reached(rig.world(), t)) break;
  }
  line.End();
  pass.renderer = rig.RendererDescription();
  pass.stack = stack.Name();
  pass.end = rig.world().time();
  for (const sim::LaserEdge& e : rig.world().laser_edges()) {
    if (e.t <= pass.end) pass.laser.push_back({e.t, e.high});
  }
  pass.targets = rig.world().targets();
  BenchRunResult r = loop.Finish(pass);
  r.client_wall_ms = std::move(stack.walls_ms);
  r.timing.physics_s = rig.timing().physics_s;
  r.timing.render_s = rig.timing().render_s;
  r.timing.perception_s = perception_s;
  if (recording) {
    recording->targets = std::move(pass.targets);
    recording->laser = std::move(pass.laser);
    recording->start = pass.start;
    recording->end = pass.end;
    recording->renderer = std::move(pass.renderer);
    recording->stack = std::move(pass.stack);
  }
  return r;
}

BenchRunResult Replay(const TubeBenchConfig& config, const PassRecording& pass) {
  PassLoop loop(config, std::make_shared<RecordedDetector>());
  for (const RecordedFrame& f : pass.frames) (void)loop.Frame(f);
  return loop.Finish(pass);
}

// The calibration passes' config: the known speed and a counted set of targets.
TubeBenchConfig CalibrationPassConfig(const TubeBenchConfig& config) {
  TubeBenchConfig c = config;
  c.rig.world.belt.speed = config.calibration.speed;
  c.rig.world.targets.list.clear();
  c.rig.world.targets.count = config.calibration.passes;
  return c;
}

// The measured run with the latency the calibration passes gave.
void Conclude(const TubeBenchConfig& config, const std::pair<double, int>& latency,
              BenchRunResult* r) {
  r->summary.seed = config.seed;
  r->summary.calibration_targets = latency.second;
  Summarise(latency.first, &r->targets, &r->summary);
}

}  // namespace

BenchRunResult RunBench(const TubeBenchConfig& config, const BenchRunOptions& options,
                        BenchRecording* recording) {
  // One detector (one loaded model) for the calibration passes and the measured run; the
  // tracker and the PTA start afresh in each pass. The calibration config changes only belt
  // speed and targets, never perception.
  const std::shared_ptr<perception::Detector> detector =
      config.pipeline.stack == perception::PerceptionStack::kBuiltin
          ? std::shared_ptr<perception::Detector>(
                perception::MakeDetector(config.pipeline.detector))
          : std::make_shared<RecordedDetector>();  // each pass starts its own external client
  if (recording) *recording = {};
  // Calibration passes at the known speed: the mean PTA-minus-laser rising-edge offset.
  std::pair<double, int> latency{0.0, 0};
  BenchRunResult calib;
  if (config.calibration.passes > 0) {
    calib =
        Simulate(CalibrationPassConfig(config), detector, {}, options.on_any_frame,
                 options.progress, "calibration", recording ? &recording->calibration : nullptr);
    latency = CalibratedLatency(calib.targets);
    if (recording) recording->has_calibration = true;
  }

  BenchRunResult r = Simulate(config, detector, options.on_frame, options.on_any_frame,
                              options.progress, "run", recording ? &recording->run : nullptr);
  r.timing.physics_s += calib.timing.physics_s;
  r.timing.render_s += calib.timing.render_s;
  r.timing.perception_s += calib.timing.perception_s;
  Conclude(config, latency, &r);
  return r;
}

BenchRunResult ReplayBench(const TubeBenchConfig& config, const BenchRecording& recording) {
  std::pair<double, int> latency{0.0, 0};
  if (recording.has_calibration) {
    latency =
        CalibratedLatency(Replay(CalibrationPassConfig(config), recording.calibration).targets);
  }
  BenchRunResult r = Replay(config, recording.run);
  Conclude(config, latency, &r);
  return r;
}

}  // namespace silbench::bench
