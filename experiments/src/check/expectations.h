// The expectations file of `silbench check` (check_job.h has its format) and the kind of
// target it checks. Private to experiments/src/check.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace silbench::experiments {

enum class CheckTarget { kTube, kLitchi, kExperiment };

// An experiment (it has a grid or cells), a litchi scene (bench: litchi) or a tube scene.
CheckTarget CheckTargetOf(const std::string& path);

// The metrics each kind of cell carries; the run's counts sum over a sweep's cells.
extern const std::vector<std::string> kRunMetrics;
extern const std::vector<std::string> kPickingMetrics;
extern const std::vector<std::string> kPickingOverall;
// `silbench preposition`'s metrics (cell preposition of an orchard scene).
extern const std::vector<std::string> kPrepositionMetrics;
extern const std::vector<std::string> kFruitTrackMetrics;  // an orchard scene's cell fruit_track
extern const std::set<std::string> kSummed;

struct Check {
  std::string metric;
  std::string cell;  // "" = the target's default
  bool has_min = false, has_max = false, baseline = false;
  double min = 0.0, max = 0.0, relative = 0.0, absolute = 0.0;
  int line = 0;
};

struct Expectations {
  std::string path;
  int targets = 0, clusters = 0, views = 0;
  int sequences = 0;  // an orchard scene's fruit-track sequences (0: 1)
  bool quick = false;
  std::vector<std::string> set;
  std::vector<int> set_lines;  // each set entry's line in the file
  std::string baseline;        // resolved path; empty: none
  double relative = 0.1, absolute = 0.0;
  std::vector<Check> checks;
};

// InputError naming the file, the key and the line.
Expectations LoadExpectations(const std::string& path, CheckTarget kind);

}  // namespace silbench::experiments
