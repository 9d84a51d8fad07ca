#include "silbench/perception/detector_config.h"

#include "silbench/core/config_error.h"

namespace silbench::perception {

const char* DetectorKindName(DetectorKind kind) {
  return kind == DetectorKind::kOnnx ? "onnx" : "classical";
}

void DetectorConfig::Validate() const {
  classical.Validate();
  onnx.Validate();
  if (kind == DetectorKind::kOnnx && onnx.model.empty()) {
    throw ConfigError("model", "an onnx detector needs a model file");
  }
  ValidateSection("error_model", error_model);
}

std::string DetectorLabel(const DetectorConfig& config) {
  if (config.kind == DetectorKind::kOnnx) return OnnxDetectorLabel(config.onnx.model);
  return "classical_hsv";
}

std::unique_ptr<Detector> MakeDetector(const DetectorConfig& config) {
  if (config.kind == DetectorKind::kOnnx) return std::make_unique<OnnxDetector>(config.onnx);
  return std::make_unique<ClassicalDetector>(config.classical);
}

}  // namespace silbench::perception
