// Everything a tube trigger bench scene says, composed of the configs each module owns: the rig
// (sim: world, camera, lighting, lab), the perception stack under test (perception), the edge
// device that runs it, the calibration passes, which targets the tracker scoring leaves out, and
// what `silbench dataset` makes of the scene (the loop never reads the dataset section).
// Built once by the scene loader (scene_loader.h) and validated there; immutable afterwards.
// A sweep cell or a dataset unit copies it and changes its own copy.
#pragma once

#include <cstdint>
#include <string>

#include "silbench/bench/loop/edge_device.h"
#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/dataset_config.h"
#include "silbench/perception/trigger_pipeline.h"
#include "silbench/sim/tube_bench_rig_config.h"

namespace silbench::bench {

// The fixed-latency calibration of paper 004 §2.3: targets passed at a known speed before the
// measured run; the mean offset of their PTA and laser rising edges is the device latency.
struct CalibrationConfig {  // the scene's perception.calibration section
  int passes = 3;           // 0 = none
  double speed = 0.3;       // m/s, the known speed

  // ConfigError: passes, speed
  void Validate() const;
};

struct TubeBenchConfig {
  std::uint64_t seed = 1;   // the run's: every random stream derives from it
  std::string source_file;  // the scene file (for messages)
  sim::TubeBenchRigConfig rig;
  perception::TriggerPipelineConfig pipeline;  // perception.detector, .tracker, .trigger
  EdgeDeviceConfig device;                     // perception.device
  CalibrationConfig calibration;               // perception.calibration
  DistractorThresholds scoring;                // scoring: the closed loop's MOT scoring
  DatasetConfig dataset;                       // dataset: what `silbench dataset` makes of it

  void Validate() const;  // ConfigError with the scene file's key ("perception.tracker.low_thresh")
  // dataset.frame_stride against camera.fps (what `silbench dataset` needs of the two).
  // ConfigError(dataset.frame_stride) when it does not divide fps or exceeds it.
  void ValidateDatasetRate() const;
};

// The camera as the perception stack knows it: its rate and image size.
perception::PipelineCamera PipelineCameraOf(const sim::CameraConfig& camera);

}  // namespace silbench::bench
