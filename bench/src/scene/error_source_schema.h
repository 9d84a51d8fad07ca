// The scene keys of the error sources (docs/error_sources.md): the tube camera's auto exposure
// and imager, and the detector error model. Private to the scene loader (scene_loader.cc and the
// benches' schema files read the rest).
#pragma once

#include "silbench/perception/detector_error_model.h"
#include "silbench/sim/render/imager.h"
#include "yaml_reader.h"

namespace silbench::bench {

void ReadAutoExposure(YamlReader& r, const YAML::Node& n, sim::render::AutoExposureConfig* e);
void ReadImager(YamlReader& r, const YAML::Node& n, sim::render::ImagerConfig* i);
void ReadErrorModel(YamlReader& r, const YAML::Node& n, perception::DetectorErrorModelConfig* e);

}  // namespace silbench::bench
