// Which detector the trigger pipeline runs, and its settings: the scene's perception.detector
// section. The keys of every kind sit flat in that section (hue_min ... for classical, model,
// input_size ... for onnx), so a scene can carry both and `kind` alone switches.
#pragma once

#include <memory>
#include <string>

#include "silbench/perception/classical_detector.h"
#include "silbench/perception/detector_error_model.h"
#include "silbench/perception/onnx_detector.h"

namespace silbench::perception {

enum class DetectorKind { kClassical, kOnnx };
const char* DetectorKindName(DetectorKind kind);  // classical, onnx

struct DetectorConfig {
  DetectorKind kind = DetectorKind::kClassical;
  ClassicalDetectorConfig classical;
  OnnxDetectorConfig onnx;
  // Applied to the detector's boxes in the loop (TriggerPipeline::Process), off by default.
  DetectorErrorModelConfig error_model;

  void Validate() const;  // both kinds' fields; a model path when kind is onnx; error_model.*
};

// What summaries call the chosen detector: classical_hsv, or onnx:<model file name>.
std::string DetectorLabel(const DetectorConfig& config);

// The detector `config` chooses (InputError from an ONNX model that does not load).
// An invalid config of the chosen kind is a bug: std::logic_error (the detector's RequireValid).
std::unique_ptr<Detector> MakeDetector(const DetectorConfig& config);

}  // namespace silbench::perception
