// `silbench track`: replays detections recorded elsewhere (a robot's log, or `silbench run`'s own
// detections.csv) through the same ByteTrack and PTA trigger, so the tracker can be examined on
// its own. Inputs: MOTChallenge det.txt (frame, -1, left, top, w, h, score, ...; 1-based frames
// and pixels) or silbench's detections.csv (frame, time_ns, x0, y0, x1, y1, score, class), plus
// optionally the run's frames.csv (which frames the device processed and when its results were
// out); without it every frame from the first to the last is processed at capture time +
// perception.device.latency_ms. Tracker, trigger line, frame rate and image size come from the
// scene (perception.*, camera.*).
#pragma once

#include <ostream>
#include <string>

#include "silbench/bench/metrics/tracking_metrics.h"
#include "silbench/bench/scene/tube_bench_config.h"

namespace silbench::experiments {

struct TrackJobOptions {
  std::string detections;  // det.txt or detections.csv
  std::string frames;      // frames.csv; empty: frames.csv beside a detections.csv, if there
  std::string gt;          // MOTChallenge gt.txt to score the tracks against; empty: none
  std::string out_dir;
};

struct TrackJobOutcome {
  std::int64_t frames = 0;
  std::int64_t detections = 0;
  int tracks = 0;    // distinct track ids
  int triggers = 0;  // PTA triggers
  bool scored = false;
  bench::TrackingMetrics tracking;  // against options.gt
};

// Writes DIR/tracks.csv, DIR/events.csv (the formats of `silbench run`) and DIR/mot/track.txt
// (MOTChallenge tracker output: frame, id, left, top, w, h, score, -1, -1, -1 with 1-based frames
// and pixels, Kalman boxes); with a gt.txt also DIR/tracking.json (metrics/tracking_metrics.h:
// CLEAR, Identity and HOTA, frames matched by their MOTChallenge numbers). InputError naming
// file and line for malformed input.
TrackJobOutcome RunTrackJob(const bench::TubeBenchConfig& config, const TrackJobOptions& options,
                            std::ostream& log);

}  // namespace silbench::experiments
