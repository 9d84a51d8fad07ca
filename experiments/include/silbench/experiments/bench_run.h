// The closed loop of the trunk trigger bench (paper 004 §2.3): the simulated bench renders frames
// at the camera rate, an emulated edge device runs the perception stack on them (detector ->
// ByteTrack -> PTA) with its processing latency and frame budget, and the PTA signal is scored
// against the laser through-beams on one time base, as the bench's oscilloscope does.
//
// Metrics per target (matched by time window and, through per-frame ground-truth association,
// by track id): L1 = v * laser pulse duration, L2 = v * PTA pulse duration, Err = |L1 - L2| / 2,
// T = Err / v, the centre offset after the fixed-latency calibration (calibration passes at a
// known speed, rising edges aligned), triggered or missed, id switches. Per run: Ptrig and the
// rest of RunSummary. Ground truth reaches only this scoring, never the perception stack.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/pta_trigger.h"
#include "silbench/sim/scene/scene_config.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::experiments {

struct TargetRecord {
  int id = 0;
  double diameter_m = 0.0;
  bool passed = false;     // crossed the beam plane: counts in the total
  bool triggered = false;  // a PTA trigger of its track fired
  int track_id = -1;       // the track associated with it most often (-1: none)
  int id_switches = 0;
  SimTime laser_rise = -1, laser_fall = -1;
  SimTime pta_rise = -1, pta_fall = -1;
  SimTime trigger_time = -1;
  double v_mps = 0.0;  // encoder speed at the laser's rising edge
  double l1_m = 0.0, l2_m = 0.0, err_m = 0.0, t_s = 0.0;
  double centre_offset_m = 0.0;  // v * ((PTA centre - calibrated latency) - laser centre)
  bool measured = false;         // both pulses found, so L1, L2, Err, T are valid
};

struct RunSummary {
  int triggered = 0;
  int total = 0;
  double ptrig = 0.0;
  double err_mean_m = 0.0, err_std_m = 0.0;
  double t_mean_s = 0.0, t_std_s = 0.0;
  double centre_offset_mean_m = 0.0, centre_offset_std_m = 0.0;
  int measured = 0;  // targets with both pulses (the Err statistics are over these)
  double calibration_latency_s = 0.0;  // fixed latency from the calibration passes
  int calibration_targets = 0;
  int false_triggers = 0;  // PTA triggers of tracks that belong to no target
  int id_switches = 0;
  std::int64_t frames = 0;
  std::int64_t frames_dropped = 0;
  std::uint64_t seed = 0;
};

struct SignalEdgeRow {
  SimTime t = 0;
  bool high = false;
};

struct TrackRow {
  std::int64_t frame = 0;
  SimTime t = 0;
  perception::Track track;
};

struct DetectionRow {
  std::int64_t frame = 0;
  SimTime t = 0;
  perception::Detection detection;
};

// What the emulated device did with each frame: its capture time, whether it was processed
// (else dropped over budget) and when its results were out (capture + processing time).
struct DeviceFrameRow {
  std::int64_t frame = 0;
  SimTime t = 0;
  bool processed = false;
  SimTime t_event = -1;  // -1 for a dropped frame
};

// One processed (or dropped) frame, for writers that draw it.
struct FrameView {
  const sim::RigFrame* frame = nullptr;
  bool dropped = false;
  const std::vector<perception::Detection>* detections = nullptr;
  const std::vector<perception::Track>* tracks = nullptr;
  const perception::TriggerLine* line = nullptr;
  bool pta_high = false;
};
using FrameCallback = std::function<void(const FrameView&)>;

// Wall time by stage (calibration passes included), for benchmarks and progress only.
struct RunTiming {
  double physics_s = 0.0;
  double render_s = 0.0;
  double perception_s = 0.0;  // detector, tracker, PTA
};

struct BenchRunResult {
  std::vector<TargetRecord> targets;
  RunSummary summary;
  std::vector<SignalEdgeRow> laser;  // sensor output edges
  std::vector<SignalEdgeRow> pta;    // PTA digital output edges (event time = capture + latency)
  std::vector<perception::TriggerEvent> triggers;
  std::vector<perception::SignalEdge> pta_track_edges;
  std::vector<TrackRow> tracks;
  std::vector<DetectionRow> detections;
  std::vector<DeviceFrameRow> frames;
  std::vector<std::pair<SimTime, double>> encoder;  // (frame time, encoder speed)
  SimTime start = 0;                                // first frame's capture time
  SimTime end = 0;                                  // simulated until
  RunTiming timing;
  std::string renderer;  // the GL renderer that drew the frames
};

struct BenchRunOptions {
  FrameCallback on_frame;  // called for every frame of the measured run (not calibration)
  std::function<void()> on_any_frame;  // called for every frame, calibration included
  bool progress = false;               // progress line on stderr
};

// Runs calibration passes (perception.calibration) and then the measured run of `config`.
BenchRunResult RunBench(const sim::SceneConfig& config, const BenchRunOptions& options = {});

// The perception configs a scene asks for.
perception::ByteTrackConfig TrackerConfigFor(const sim::SceneConfig& config);
perception::TriggerLine TriggerLineFor(const sim::SceneConfig& config);

}  // namespace silbench::experiments
