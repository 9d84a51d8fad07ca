// The files one closed-loop run writes (`silbench run`), which the sweep's cells, the replay
// (`silbench track`) and the regression gate read or write too. Text in, text out: the callers
// put it into files.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

// summary.json's text (keys in a fixed order; the same run gives the same bytes).
std::string SummaryJson(const bench::BenchRunResult& result, const bench::TubeBenchConfig& config);

// trace.csv: the oscilloscope, both signals and the encoder speed on one time base, sampled at
// rate_hz from the first frame to the end of the run.
// rate_hz must be positive (not checked).
std::string TraceCsv(const bench::BenchRunResult& result, double rate_hz);

// targets.csv's text: one row per target (ids, pulses in ns, L1, L2, Err, T, centre offset).
std::string TargetsCsv(const bench::BenchRunResult& result);

// The perception logs of a run, numbers written exactly (shortest round-trip form), so that
// `silbench track` can replay detections.csv + frames.csv bit for bit:
// tracks.csv (frame, time_ns, track_id, detection box, Kalman box, score, matched),
// detections.csv (frame, time_ns, x0, y0, x1, y1, score, class), frames.csv (frame, time_ns,
// processed, event_time_ns) and events.csv (PTA triggers and per-track signal edges).
std::string TracksCsv(const std::vector<bench::TrackRow>& rows);
std::string DetectionsCsv(const std::vector<bench::DetectionRow>& rows);
std::string FramesCsv(const std::vector<bench::DeviceFrameRow>& rows);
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
std::vector<bench::DeviceFrameRow> ReadFramesCsv(const std::string& path);

// MOTChallenge ground truth, gt.txt: frame, id, left, top, w, h, conf, class, visibility
// (1-based frames and pixels), taken as TrackEval's MOT17 preprocessing takes it: rows with
// conf 0 are dropped, classes 2, 7, 8 and 12 are distractors, any other class but 1 is dropped.
// InputError naming the file, the column and the line.
bench::MotFrameBoxes ReadMotGroundTruth(const std::string& path);

// gt.txt rows (conf 1, class 1, or 8 for a distractor, the visibility) and tracker rows
// (frame, id, left, top, w, h, score, -1, -1, -1), ascending frame then id.
std::string MotGroundTruthText(const bench::MotFrameBoxes& frames);
std::string MotTrackerText(const bench::MotFrameBoxes& frames);
// The tracking metrics as JSON (MOTA, MOTP, IDF1, IDP, IDR, IDSW, HOTA, DetA, AssA, LocA, their
// recall/precision parts, and the counts).
nlohmann::ordered_json TrackingMetricsJson(const bench::TrackingMetrics& metrics);

// A MOTChallenge sequence's seqinfo.ini: frameRate, seqLength, imWidth, imHeight (InputError
// naming the file, the key and the line when one is missing or out of range).
struct MotSeqinfoData {
  double fps = 0.0;
  std::int64_t length = 0;
  int width = 0, height = 0;
};
MotSeqinfoData ReadMotSeqinfo(const std::string& path);

// seqinfo.ini of a sequence of `length` frames.
std::string MotSeqinfo(const std::string& name, double fps, std::int64_t length, int width,
                       int height);

}  // namespace silbench::experiments
