// The scene schema split by bench, private to the scene loader: the readers of the sections both
// benches share (scene_loader.cc) and each bench's whole scene (tube_bench_schema.cc,
// litchi_bench_schema.cc). Each reads a section's keys into a module's config, in place; every
// error is an InputError naming the file, the dotted key and the line (yaml_reader.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/bench/scene/tube_bench_config.h"
#include "yaml_reader.h"

namespace silbench::bench::scene_schema {

// Sections both benches read (scene_loader.cc).
void ReadLighting(YamlReader& r, const YAML::Node& n, sim::LightingConfig* l);
// `name`: a list of {position, size, yaw_deg, pitch_deg, color}, with `shapes` also
// shape: box | leaf (the tube bench's scenery.props are boxes; the litchi bench's props either).
Field Props(const char* name, std::vector<sim::PropConfig>* out, bool shapes);
void ReadRender(YamlReader& r, const YAML::Node& n, sim::render::GlBackend* backend);
void ReadDepth(YamlReader& r, const YAML::Node& n, const std::string& p,
               sim::render::DepthNoiseConfig* d);
void ReadSeed(YamlReader& r, const YAML::Node& root, std::uint64_t* seed);
void ReadClassList(YamlReader& r, const YAML::Node& d, const std::string& key,
                   std::vector<int>* classes);
void ReadDetector(YamlReader& r, const YAML::Node& d, const std::string& path,
                  perception::DetectorConfig* detector, bool error_model,
                  std::vector<std::string> more_sections = {});
void ReadTracker(YamlReader& r, const YAML::Node& t, const std::string& path,
                 perception::ByteTrackConfig* tracker, std::vector<Field> more);
void ReadDataset(YamlReader& r, const YAML::Node& n, DatasetConfig* d);

// A whole scene file of each bench: its top-level keys, every section, `assets_dir` as written.
void ReadTubeScene(YamlReader& r, const YAML::Node& root, TubeBenchConfig* c,
                   std::string* assets_dir);  // tube_bench_schema.cc
void ReadLitchiScene(YamlReader& r, const YAML::Node& root, LitchiBenchConfig* c,
                     std::string* assets_dir);  // litchi_bench_schema.cc

}  // namespace silbench::bench::scene_schema
