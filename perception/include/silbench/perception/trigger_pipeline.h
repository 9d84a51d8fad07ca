// The perception stack of the trunk trigger bench as it runs on the robot (paper 004 §2.1-2.3):
// detector -> ByteTrack -> box choice -> PTA line-crossing trigger, one object per run. The
// closed loop, `silbench track`'s replay and the benchmarks all drive this one class, so they
// cannot disagree about how the stages are glued.
//
// Process(frame, t_event): the frame's pixels through the detector, its detections through the
// tracker (time = the frame's capture time), the tracks' chosen boxes through the PTA, whose
// edges are stamped t_event (when the device's results are out: capture + processing time).
// Process is Detect (the detector, on the undistorted frame when so configured) then Decide (the
// detector error model, then the tracker and the PTA): a loop that records Detect's output can
// replay Decide under another error model, tracker or trigger config and get what the live loop
// would have. Track(detections, t_capture, t_event) runs the tracker and the PTA on given
// detections (a replay of detections.csv, or a detector that ran elsewhere).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/core/sensor_frame.h"
#include "silbench/core/sim_time.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/detector_config.h"
#include "silbench/perception/detector_error_model.h"
#include "silbench/perception/external/external_stack.h"
#include "silbench/perception/frame_undistorter.h"
#include "silbench/perception/pta_trigger.h"

namespace silbench::perception {

// Which box of a track the PTA sees: the Kalman filter's (smooth, predicted through misses) or
// the matched detection's (raw).
enum class TrackBoxSource { kKalman, kDetection };
const char* TrackBoxSourceName(TrackBoxSource source);  // kalman, detection

struct TriggerConfig {
  // Virtual line AB in pixels [ax, ay, bx, by]; empty = vertical through the image centre.
  std::vector<double> line;
  TrackBoxSource box = TrackBoxSource::kKalman;

  void Validate() const;  // ConfigError: line, line[i]
  // `line` when it has four values, else CentreVerticalLine(width, height); pixels.
  TriggerLine LineFor(int width, int height) const;
};

struct TriggerPipelineConfig {
  // Undistort each frame with the camera's reported lens distortion before the detector (the
  // trigger line then lies in the undistorted image); false: the detector sees the lens's pixels.
  bool undistort = false;
  DetectorConfig detector;
  ByteTrackConfig tracker;  // frame_rate: set by the pipeline from the camera's
  TriggerConfig trigger;
  // builtin: the stages above; external: the process of `external` (docs/dut_protocol.md), in
  // detections mode in place of the detector (undistort, the error model, the tracker and the
  // trigger as above), in events mode in place of the whole stack.
  PerceptionStack stack = PerceptionStack::kBuiltin;
  ExternalStackConfig external;

  void Validate() const;  // detector.*, tracker.*, trigger.*, external.* (when external)
};

// The camera the pipeline will see frames of: its rate (the tracker's Kalman step) and image
// size (the default trigger line).
struct PipelineCamera {
  double fps = 30.0;
  int width = 0, height = 0;
};

struct PipelineOutput {
  std::vector<Detection> detections;
  std::vector<Track> tracks;
  PtaOutput pta;
};

class TriggerPipeline {
 public:
  // An invalid config (config.detector included) is a bug: std::logic_error (RequireValid).
  // The detector is `detector` when given (one loaded model shared by the passes of a run, used
  // by one pipeline at a time), else built from config.detector (an ONNX detector loads its
  // model: InputError when it does not load).
  // `seed` draws the detector error model's errors (config.detector.error_model), per frame.
  TriggerPipeline(const TriggerPipelineConfig& config, const PipelineCamera& camera,
                  std::shared_ptr<Detector> detector = nullptr, std::uint64_t seed = 0);

  // Detect passes on the detector's exceptions (std::invalid_argument for a frame without RGB,
  // DutError from an external detector); Decide and Track throw nothing of their own.
  PipelineOutput Process(const SensorFrame& frame, SimTime t_event);
  DetectedFrame Detect(const SensorFrame& frame);
  PipelineOutput Decide(const DetectedFrame& detected, SimTime t_event);
  PipelineOutput Track(std::vector<Detection> detections, SimTime t_capture, SimTime t_event);

  const TriggerLine& line() const { return pta_.line(); }
  bool signal() const { return pta_.signal(); }  // the PTA's digital output now
  const Detector& detector() const { return *detector_; }

 private:
  std::shared_ptr<Detector> detector_;
  std::unique_ptr<FrameUndistorter> undistorter_;  // null: frames as the camera gives them
  DetectorErrorModelConfig error_model_;
  std::uint64_t seed_ = 0;
  ByteTracker tracker_;
  PtaTrigger pta_;
  TrackBoxSource box_;
};

}  // namespace silbench::perception
