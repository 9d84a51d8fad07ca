// `silbench run`: one closed-loop bench run (calibration passes, then the measured targets),
// written as summary.json, targets.csv, trace.csv (the oscilloscope), tracks.csv,
// detections.csv, events.csv, trace.png (Fig. 11 style) and, with --video, an annotated PNG
// sequence under video/.
#pragma once

#include <iosfwd>
#include <string>

#include "silbench/experiments/loop/bench_run.h"
#include "silbench/experiments/scene/tube_bench_config.h"

namespace silbench::experiments {

struct RunJobOptions {
  std::string out_dir;
  bool video = false;
  bool progress = false;
  double trace_rate_hz = 1000.0;  // oscilloscope sample rate
};

// Throws InputError for bad input before anything is written.
BenchRunResult RunBenchJob(const TubeBenchConfig& config, const RunJobOptions& options,
                           std::ostream& log);

// summary.json's text (keys in a fixed order; the same run gives the same bytes).
std::string SummaryJson(const BenchRunResult& result, const TubeBenchConfig& config);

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

// Draws the laser and PTA signals on one time axis: the whole run above, the first measured
// target enlarged below (with L1 and L2). RGB image, width x height.
ImageRgb8 PlotTrace(const BenchRunResult& result, int width = 1200, int height = 560);

// Draws detections, tracks with ids, the trigger line (red while the PTA output is high) and
// the time on a copy of the frame.
ImageRgb8 AnnotateFrame(const FrameView& view);

}  // namespace silbench::experiments
