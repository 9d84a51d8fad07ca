// The scene loader's model probes that passed in this process (private to bench/src/scene): a
// dataset loads its scene again for every view, and a probe is a model load and a forward (about
// a tenth of an orchard view's time), so each passes once. A probe is known by what it checked:
// the model file (its path, size and modification time) and the settings it runs it with; a
// changed file is probed again.
#pragma once

#include <string>

#include "silbench/perception/onnx_detector.h"

namespace silbench::bench {

// The probe's key for `c` of `kind` ("detector", "segmenter"); empty when the file cannot be
// stat'ed (the probe then runs and reports it).
std::string ProbeKey(const char* kind, const perception::OnnxDetectorConfig& c);
// Whether the probe of `key` passed before in this process (never for an empty key).
bool ProbePassed(const std::string& key);
// Records that it passed (thread-safe).
void RememberProbe(const std::string& key);

}  // namespace silbench::bench
