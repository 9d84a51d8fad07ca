// The files one closed-loop run writes (`silbench run`), which the sweep's cells, the replay
// (`silbench track`) and the regression gate read or write too. Text in, text out: the callers
// put it into files.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "silbench/experiments/loop/bench_run.h"
#include "silbench/experiments/scene/tube_bench_config.h"

namespace silbench::experiments {

// summary.json's text (keys in a fixed order; the same run gives the same bytes).
std::string SummaryJson(const BenchRunResult& result, const TubeBenchConfig& config);

// trace.csv: the oscilloscope, both signals and the encoder speed on one time base, sampled at
// rate_hz from the first frame to the end of the run.
std::string TraceCsv(const BenchRunResult& result, double rate_hz);

// targets.csv's text: one row per target (ids, pulses in ns, L1, L2, Err, T, centre offset).
std::string TargetsCsv(const BenchRunResult& result);

// The perception logs of a run, numbers written exactly (shortest round-trip form), so that
// `silbench track` can replay detections.csv + frames.csv bit for bit:
// tracks.csv (frame, time_ns, track_id, detection box, Kalman box, score, matched),
// detections.csv (frame, time_ns, x0, y0, x1, y1, score, class), frames.csv (frame, time_ns,
// processed, event_time_ns) and events.csv (PTA triggers and per-track signal edges).
std::string TracksCsv(const std::vector<TrackRow>& rows);
std::string DetectionsCsv(const std::vector<DetectionRow>& rows);
std::string FramesCsv(const std::vector<DeviceFrameRow>& rows);
std::string EventsCsv(const std::vector<perception::TriggerEvent>& triggers,
                      const std::vector<perception::SignalEdge>& edges);

// Detections recorded elsewhere: MOTChallenge det.txt (frame, -1, left, top, w, h, score, ...;
// 1-based frames and pixels) or silbench's detections.csv (frame, time_ns, x0, y0, x1, y1,
// score, class). InputError naming the file and line for malformed rows.
struct RecordedDetections {
  std::map<std::int64_t, std::vector<perception::Detection>> by_frame;
  std::map<std::int64_t, SimTime> time_of_frame;  // silbench CSV: the capture times it lists
  bool mot = false;
  std::int64_t detections = 0;
};
RecordedDetections ReadDetectionsFile(const std::string& path);

// frames.csv of a run; InputError naming the file and line.
std::vector<DeviceFrameRow> ReadFramesCsv(const std::string& path);

}  // namespace silbench::experiments
