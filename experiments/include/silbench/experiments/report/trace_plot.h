// Pictures of a closed-loop run, for people: the oscilloscope view and annotated frames.
#pragma once

#include "silbench/bench/loop/bench_run.h"
#include "silbench/core/image.h"

namespace silbench::experiments {

// Draws the laser and PTA signals on one time axis: the whole run above, the first measured
// target enlarged below (with L1 and L2). RGB image, width x height.
ImageRgb8 PlotTrace(const bench::BenchRunResult& result, int width = 1200, int height = 560);

// Draws detections, tracks with ids, the trigger line (red while the PTA output is high) and
// the time on a copy of the frame.
ImageRgb8 AnnotateFrame(const bench::FrameView& view);

}  // namespace silbench::experiments
