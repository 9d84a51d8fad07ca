// Bench recordings (loop/bench_run.h, BenchRecording) on disk: CBOR (nlohmann/json), doubles
// stored exactly, so a replay of a loaded recording gives the bytes a replay of the original does.
#pragma once

#include <string>

#include "silbench/bench/loop/bench_run.h"

namespace silbench::experiments {

std::string EncodeRecording(const bench::BenchRecording& recording);
// Throws InputError naming `path` when the bytes are not a recording of this format.
bench::BenchRecording DecodeRecording(const std::string& bytes, const std::string& path);

}  // namespace silbench::experiments
