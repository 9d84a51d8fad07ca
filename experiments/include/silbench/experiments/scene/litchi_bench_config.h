// Everything a litchi picking-bench scene says (bench: litchi), composed of the configs each
// module owns: the cluster's physics (sim), the cameras and what surrounds the cluster (sim),
// the picking stack under test (perception), how its results are scored, and what
// `silbench dataset` makes of the scene. Built and validated once by the scene loader.
#pragma once

#include <cstdint>
#include <string>

#include "silbench/experiments/dataset/dataset_config.h"
#include "silbench/perception/picking/picking_config.h"
#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/physics/cluster_config.h"

namespace silbench::experiments {

// How the picking bench scores a predicted point (the scene's picking.r1, .r2, .type_b_offset).
struct PickingScoringConfig {
  // Fault-tolerance radii around P' (paper 001 gives no values; ours).
  double r1 = 0.010;            // m, ideal ("preferred picking")
  double r2 = 0.020;            // m, maximum ("alternative picking")
  double type_b_offset = 0.10;  // type B when P' is this fraction of the box width off its mid-line

  void Validate() const;
};

struct LitchiBenchConfig {
  std::uint64_t seed = 1;
  std::string source_file;
  sim::ClusterWorldConfig world;  // physics, cluster, settle
  sim::LitchiRigConfig rig;       // stereo, rgbd, lighting, background_color
  perception::PickingConfig picking;
  PickingScoringConfig scoring;
  DatasetConfig dataset;

  void Validate() const;  // ConfigError with the scene file's key
};

}  // namespace silbench::experiments
