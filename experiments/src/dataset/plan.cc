// How a dataset is cut into units and splits, and what its files are called.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "dataset/dataset_internal.h"
#include "silbench/core/errors.h"
#include "silbench/core/parse.h"
#include "silbench/core/random.h"

namespace silbench::experiments {
namespace dataset_detail {

// The augmentation variants of one render: "" is the original.
std::vector<std::string> Variants(const bench::DatasetAugmentation& a) {
  std::vector<std::string> v{""};
  if (a.mode != bench::AugmentMode::kExpand) return v;
  if (a.motion_blur.enabled) v.push_back("blur");
  if (a.copy_cut.enabled) v.push_back("cut");
  if (a.brightness.enabled) v.push_back("bright");
  if (a.sharpen.enabled) v.push_back("sharp");
  return v;
}

std::string ImageName(int unit, int render, const std::string& variant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%05d_%03d%s%s", unit, render, variant.empty() ? "" : "_",
                variant.c_str());
  return buf;
}

std::string SequenceName(int unit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "seq%05d", unit);
  return buf;
}

Plan MakePlan(const DatasetScene& scene, const DatasetOptions& o) {
  const bench::DatasetConfig& d = scene.dataset();
  Plan p;
  p.litchi = scene.litchi;
  p.images = o.images;
  p.renders_per_unit = p.litchi ? d.views_per_cluster : d.frames_per_sequence;
  p.variants = Variants(d.augment);
  p.images_per_unit = p.renders_per_unit * static_cast<int>(p.variants.size());
  p.units = (o.images + p.images_per_unit - 1) / p.images_per_unit;
  if (p.litchi) {
    p.class_names = d.maturity_classes
                        ? std::vector<std::string>{"ripe_fruit", "half_mature_fruit", "cluster"}
                        : std::vector<std::string>{"fruit", "cluster"};
    if (d.stem_class) p.class_names.push_back("stem");
  } else {
    p.class_names = {d.class_name};
  }
  // Units per split: largest remainder, at least one for every share > 0 when there are enough.
  int count[3] = {0, 0, 0};
  double rest[3];
  int given = 0;
  for (int s = 0; s < 3; ++s) {
    const double want = o.split[static_cast<std::size_t>(s)] * p.units;
    count[s] = static_cast<int>(std::floor(want));
    rest[s] = want - count[s];
    given += count[s];
  }
  while (given < p.units) {
    const int s = static_cast<int>(std::max_element(rest, rest + 3) - rest);
    ++count[s];
    rest[s] = -1.0;
    ++given;
  }
  for (int s = 1; s < 3; ++s) {
    if (o.split[static_cast<std::size_t>(s)] > 0.0 && count[s] == 0 && count[0] > 1) {
      ++count[s];
      --count[0];
    }
  }
  if (count[0] == 0) {  // train always gets a unit
    const int s = count[1] >= count[2] ? 1 : 2;
    --count[s];
    ++count[0];
  }
  std::vector<int> order(static_cast<std::size_t>(p.units));
  for (int i = 0; i < p.units; ++i) order[static_cast<std::size_t>(i)] = i;
  std::uint64_t state = StreamSeed(scene.seed(), kSplitStream);
  for (int i = p.units - 1; i > 0; --i) {  // Fisher-Yates with a fixed generator
    state = Mix64(state + 0x9e3779b97f4a7c15ULL);
    const int j = static_cast<int>(state % static_cast<std::uint64_t>(i + 1));
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
  }
  p.unit_split.assign(static_cast<std::size_t>(p.units), 0);
  int k = 0;
  for (int s = 0; s < 3; ++s) {
    for (int n = 0; n < count[s]; ++n)
      p.unit_split[static_cast<std::size_t>(order[static_cast<std::size_t>(k++)])] = s;
  }
  return p;
}

std::string SplitText(const std::vector<double>& split) {
  std::ostringstream os;
  os << split[0] << "," << split[1] << "," << split[2];
  return os.str();
}

}  // namespace dataset_detail

std::vector<double> ParseSplit(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  const auto bad = [&](const std::string& why) {
    return InputError("--split", "--split", 0,
                      "expected train,val,test fractions summing to 1 (e.g. 0.8,0.1,0.1), " + why +
                          ": '" + text + "'");
  };
  while (std::getline(ss, part, ',')) {
    const std::optional<double> x = ParseDouble(part);
    if (!x) throw bad("not a number");
    if (!std::isfinite(*x) || *x < 0.0 || *x > 1.0) throw bad("each in [0, 1]");
    v.push_back(*x);
  }
  if (v.size() != 3) throw bad("three values");
  if (std::abs(v[0] + v[1] + v[2] - 1.0) > 1e-6) throw bad("they must sum to 1");
  if (!(v[0] > 0.0)) throw bad("the train share must be > 0");
  return v;
}

}  // namespace silbench::experiments
