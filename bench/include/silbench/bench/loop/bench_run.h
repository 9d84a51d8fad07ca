// The closed loop of the trunk trigger bench (paper 004 §2.3), wired from named parts:
//   the rig (sim::TubeBenchRig: physics, camera, ground truth) renders frames at the camera rate;
//   the edge device (EdgeDevice) decides per frame whether it is processed and when its results
//   are out; the perception stack under test (perception::TriggerPipeline: detector -> ByteTrack
//   -> PTA) runs on the processed frames; the ground-truth associator (TrackTruthAssociator)
//   matches its tracks to the targets in view; and the scorer (trigger_scoring.h) measures the
//   PTA signal against the laser through-beams on one time base, as the bench's oscilloscope
//   does. Calibration passes at a known speed come first (the fixed latency of §2.3).
// Ground truth reaches only the associator and the scorer, never the perception stack.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "silbench/bench/loop/trigger_scoring.h"
#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/tube_bench_config.h"
#include "silbench/core/sim_time.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/detection.h"
#include "silbench/perception/detector_error_model.h"
#include "silbench/perception/pta_trigger.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::bench {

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
  // The processed frames' ground truth and tracks as MOTChallenge has them (1-based frames).
  MotFrameBoxes mot_truth, mot_tracks;
  SimTime start = 0;  // first frame's capture time
  SimTime end = 0;    // simulated until
  RunTiming timing;
  std::string renderer;  // the GL renderer that drew the frames
  std::string stack;     // the stack as its label says: "builtin" or "external:<client name>"
  // An external stack's wall time per frame it answered (the measured run's), from the frame's
  // first byte written to its reply read: wall time, for the report only unless
  // perception.external.timing is measured.
  std::vector<double> client_wall_ms;
};

// A pass that stopped on a fault of an external stack (perception::DutError): what() is the
// fault's message; partial() what the pass had recorded up to the faulty frame (never scored).
class IncompleteRun : public std::runtime_error {
 public:
  IncompleteRun(const std::string& what, std::shared_ptr<BenchRunResult> partial)
      : std::runtime_error(what), partial_(std::move(partial)) {}
  const BenchRunResult& partial() const { return *partial_; }

 private:
  std::shared_ptr<BenchRunResult> partial_;
};

struct BenchRunOptions {
  FrameCallback on_frame;  // called for every frame of the measured run (not calibration)
  std::function<void()> on_any_frame;  // called for every frame, calibration included
  bool progress = false;               // progress line on stderr
};

// One frame of a recorded pass: when it was captured, the encoder's reading, what the device did
// with it and, when processed, the detector's output (the error model's inputs included) and the
// targets in view (ids, boxes and visibility: what the scorer's associator and MOT truth use).
struct RecordedFrame {
  std::int64_t index = 0;
  SimTime t = 0;
  double encoder_mps = 0.0;
  bool processed = false;
  SimTime t_event = -1;
  perception::DetectedFrame detected;
  perception::DutReply dut;  // an external stack in events mode: its reply (signal, triggers)
  sim::FrameTruth truth;     // objects only
};

// What one pass gave the perception stack and the scorer, up to the detector's output.
struct PassRecording {
  std::vector<RecordedFrame> frames;
  std::vector<sim::TargetTruth> targets;  // at the end of the pass
  std::vector<SignalEdgeRow> laser;
  SimTime start = 0, end = 0;
  std::string renderer;
  std::string stack;
};

// A bench run up to the detectors' outputs: its calibration passes (when it had any) and its
// measured run. ReplayBench runs the rest of the loop on it again (silbench calibrate fits the
// detector error model this way without rendering a frame twice).
struct BenchRecording {
  bool has_calibration = false;
  PassRecording calibration, run;
};

// Runs calibration passes (config.calibration) and then the measured run of `config`; with
// `recording`, also keeps what ReplayBench needs.
// IncompleteRun when an external stack faults in a pass; DutError when its process cannot be
// started; InputError from an ONNX model that does not load; std::logic_error for an invalid rig
// config (RequireValid).
BenchRunResult RunBench(const TubeBenchConfig& config, const BenchRunOptions& options = {},
                        BenchRecording* recording = nullptr);

// The run RunBench would give for `config` from what it recorded under a config that differs
// from `config` at most in the detector error model, the tracker and the trigger
// (perception.detector.error_model.*, perception.tracker.*, perception.trigger.*): the same
// summary and records, byte for byte, without simulating or rendering. Timing is zero.
// That the configs differ only there is not checked here (silbench calibrate checks its keys).
BenchRunResult ReplayBench(const TubeBenchConfig& config, const BenchRecording& recording);

}  // namespace silbench::bench
