// The parts of `silbench dataset` (dataset.h) that its files share: random streams, the plan of
// units and splits, what one render gives the label writers, a unit's file list, the
// randomisation of a unit's scene, and one unit's work. Private to experiments/src/dataset.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/experiments/dataset/dataset.h"
#include "silbench/experiments/dataset/dataset_labels.h"
#include "silbench/io/output_dir.h"
#include "silbench/sim/litchi_stage.h"
#include "silbench/sim/render/renderer.h"

namespace silbench::experiments::dataset_detail {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::uint64_t kUnitStream = 0x64736574;       // "dset"
constexpr std::uint64_t kRandomizeStream = 0x72616e64;  // "rand"
constexpr std::uint64_t kAugmentStream = 0x61756720;    // "aug "
constexpr std::uint64_t kSplitStream = 0x73706c74;      // "splt"
inline const char* const kSplits[3] = {"train", "val", "test"};
inline const char* const kMotBenchmark = "SILBENCH";

struct Rng {
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  double U(const Range& r) { return r.max > r.min ? U(r.min, r.max) : r.min; }
  int I(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  bool P(double p) { return U(0.0, 1.0) < p; }
  std::mt19937_64 g;
};

inline json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// One unit's scene on the tube bench: the scene file loaded with the command's --set values and
// the sequence's draws as more of them, under the unit's seed (what was drawn goes to *used:
// `set`, the scene keys and values; `drawn`, the choices behind them, for the metadata).
// std::runtime_error naming the seed and the key when the scene refuses a draw.
bench::TubeBenchConfig RandomizeTube(const DatasetScene& scene, std::uint64_t unit_seed,
                                     json* used);
// One view of a litchi cluster (or of an orchard tree's), as RandomizeTube: lighting, backdrop,
// camera positions, noise, props; the fruits' colours are jittered in *specs (not scene keys).
bench::LitchiBenchConfig RandomizeLitchi(const DatasetScene& scene, std::uint64_t view_seed,
                                         const Eigen::Vector3d& cluster_centre,
                                         std::vector<sim::ClusterSpec>* specs, json* used);

// What one render gives the label writers.
struct View {
  ImageRgb8 rgb;
  DepthImage depth;  // metres, 0 = invalid
  IdImage ids;
  CameraModel camera;
  std::vector<LabelObject> objects;
  json truth = json::array();  // per object: world facts, parallel to objects
  json info = json::object();  // time, randomisation
};

// The augmentation variants of one render: "" is the original.
std::vector<std::string> Variants(const bench::DatasetAugmentation& a);

struct Plan {
  bool litchi = false;
  int images = 0;
  int renders_per_unit = 0;
  std::vector<std::string> variants;
  int images_per_unit = 0;
  int units = 0;
  std::vector<int> unit_split;  // 0 train, 1 val, 2 test
  std::vector<std::string> class_names;
  int ImagesIn(int unit) const {
    return std::min(images_per_unit, images - unit * images_per_unit);
  }
};

std::string ImageName(int unit, int render, const std::string& variant);
std::string SequenceName(int unit);
Plan MakePlan(const DatasetScene& scene, const DatasetOptions& options);
std::string SplitText(const std::vector<double>& split);

// The files a worker wrote, with their SHA-256, relative to the dataset folder.
class UnitFiles {
 public:
  explicit UnitFiles(fs::path root) : root_(std::move(root)) {}
  std::string Full(const std::string& rel) const { return (root_ / rel).string(); }
  // Plain writes: the dataset appears by one rename of its staging folder once complete, after
  // one syncfs of the whole tree (an fsync per small file would cost more than the image).
  void Bytes(const std::string& rel, const std::string& text) {
    std::ofstream out(Full(rel), std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + Full(rel));
    files_[rel] = io::Sha256Hex(text);
  }
  // A second name for a file already written (MOTChallenge's img1/): a hard link when the file
  // system allows it, else a copy.
  void Link(const std::string& existing, const std::string& rel) {
    std::error_code ec;
    fs::create_hard_link(Full(existing), Full(rel), ec);
    if (ec) fs::copy_file(Full(existing), Full(rel));
    files_[rel] = files_.at(existing);
  }
  const std::map<std::string, std::string>& files() const { return files_; }

 private:
  fs::path root_;
  std::map<std::string, std::string> files_;
};

// A worker's renderers, kept from unit to unit.
struct WorkerRenderers {
  std::unique_ptr<sim::render::Renderer> tube, stereo, rgbd;
};

// `.work/unit_NNNNN.json`: what a unit wrote (its files with their SHA-256, its images).
std::string WorkFile(int unit);
// One unit, in a worker: renders and writes it under `root`, adds its images to *images.
void RunUnit(const DatasetScene& scene, const Plan& plan, int unit, const fs::path& root,
             std::atomic<std::int64_t>* images, WorkerRenderers* renderers);

}  // namespace silbench::experiments::dataset_detail
