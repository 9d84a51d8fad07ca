// The scene keys of the error sources (docs/error_sources.md): the cameras' auto exposure and
// imager (the tube camera's and the litchi cameras'), and the detector error model. Private to the
// scene loader (scene_loader.cc and the benches' schema files read the rest).
#pragma once

#include <string>
#include <vector>

#include "silbench/perception/detector_error_model.h"
#include "silbench/sim/render/colour_camera.h"
#include "silbench/sim/render/imager.h"
#include "yaml_reader.h"

namespace silbench::bench {

void ReadAutoExposure(YamlReader& r, const YAML::Node& n, sim::render::AutoExposureConfig* e,
                      const std::string& path = "camera.auto_exposure");
void ReadImager(YamlReader& r, const YAML::Node& n, sim::render::ImagerConfig* i,
                const std::string& path = "camera.imager");
Field ExposureModeField(sim::render::ExposureMode* out);  // auto | shutter_priority | manual

// A litchi camera's keys directly under its section (imaging, exposure_mode, ..., rgb_noise_std),
// and its subsections auto_exposure and imager under `path`.
std::vector<Field> ColourCameraFields(sim::render::ColourCameraConfig* c);
void ReadColourCameraSections(YamlReader& r, const YAML::Node& n, const std::string& path,
                              sim::render::ColourCameraConfig* c);
void ReadErrorModel(YamlReader& r, const YAML::Node& n, perception::DetectorErrorModelConfig* e);

}  // namespace silbench::bench
