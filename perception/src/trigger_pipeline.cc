#include "silbench/perception/trigger_pipeline.h"

#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

ByteTrackConfig AtFrameRate(ByteTrackConfig tracker, double fps) {
  tracker.frame_rate = fps;
  return tracker;
}

// `given`, or the detector config.detector chooses.
std::shared_ptr<Detector> DetectorOf(const TriggerPipelineConfig& config,
                                     std::shared_ptr<Detector> given) {
  if (given) return given;
  return MakeDetector(config.detector);
}

}  // namespace

const char* TrackBoxSourceName(TrackBoxSource source) {
  return source == TrackBoxSource::kDetection ? "detection" : "kalman";
}

void TriggerConfig::Validate() const {
  if (line.empty()) return;
  if (line.size() != 4) throw ConfigError("line", "must be [ax, ay, bx, by] in pixels");
  for (std::size_t i = 0; i < 4; ++i) {
    check::InRange("line[" + std::to_string(i) + "]", line[i], -1e5, 1e5);
  }
  if (line[0] == line[2] && line[1] == line[3]) throw ConfigError("line", "A and B must differ");
}

TriggerLine TriggerConfig::LineFor(int width, int height) const {
  if (line.size() == 4) {
    return {Eigen::Vector2d(line[0], line[1]), Eigen::Vector2d(line[2], line[3])};
  }
  return CentreVerticalLine(width, height);
}

void TriggerPipelineConfig::Validate() const {
  ValidateSection("detector", detector);
  ValidateSection("tracker", tracker);
  ValidateSection("trigger", trigger);
  if (stack == PerceptionStack::kExternal) ValidateSection("external", external);
}

TriggerPipeline::TriggerPipeline(const TriggerPipelineConfig& config, const PipelineCamera& camera,
                                 std::shared_ptr<Detector> detector, std::uint64_t seed)
    : detector_(DetectorOf(RequireValid(config, "TriggerPipelineConfig"), std::move(detector))),
      undistorter_(config.undistort ? std::make_unique<FrameUndistorter>() : nullptr),
      error_model_(config.detector.error_model),
      seed_(seed),
      tracker_(AtFrameRate(config.tracker, camera.fps)),
      pta_(config.trigger.LineFor(camera.width, camera.height)),
      box_(config.trigger.box) {}

PipelineOutput TriggerPipeline::Process(const SensorFrame& frame, SimTime t_event) {
  return Decide(Detect(frame), t_event);
}

DetectedFrame TriggerPipeline::Detect(const SensorFrame& frame) {
  if (undistorter_) {
    const SensorFrame seen = undistorter_->Undistort(frame);
    return DescribeDetections(seen, detector_->Detect(seen));
  }
  return DescribeDetections(frame, detector_->Detect(frame));
}

PipelineOutput TriggerPipeline::Decide(const DetectedFrame& detected, SimTime t_event) {
  return Track(ApplyDetectorErrors(error_model_, seed_, detected), detected.t_capture, t_event);
}

PipelineOutput TriggerPipeline::Track(std::vector<Detection> detections, SimTime t_capture,
                                      SimTime t_event) {
  PipelineOutput out;
  out.detections = std::move(detections);
  out.tracks = tracker_.Update(out.detections, t_capture);
  std::vector<TrackBox> boxes;
  boxes.reserve(out.tracks.size());
  for (const perception::Track& t : out.tracks) {
    boxes.push_back({t.id, box_ == TrackBoxSource::kKalman ? t.kalman_box : t.detection_box});
  }
  out.pta = pta_.Update(boxes, t_event);
  return out;
}

}  // namespace silbench::perception
