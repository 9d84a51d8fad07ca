// Benchmark: the scene's detector alone on rendered bench frames (848 x 480 by default, blur and
// noise on): the frames are rendered first, then each goes through Detector::Detect (for an ONNX
// model: letterbox, blob, forward, decode, NMS). Prints per-frame wall-time percentiles.
//
// Usage: silbench_bench_detector [--frames N] [--scene FILE] [--set k=v ...]
// For the one-core figure run it as `taskset -c 0 silbench_bench_detector`.
#include <malloc.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "frame_stats.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/perception/detector_config.h"
#include "silbench/sim/tube_bench_rig.h"

int main(int argc, char** argv) {
  // As the silbench CLI does (experiments/src/cli/main.cc): keep freed blocks in the heap.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  int frames = 200;
  std::string scene = SILBENCH_SOURCE_DIR "/scenes/tube_bench.yaml";
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--scene" && i + 1 < argc) {
      scene = argv[++i];
    } else if (a == "--set" && i + 1 < argc) {
      sets.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--scene FILE] [--set k=v ...]\n", argv[0]);
      return a == "--help" ? 0 : 2;
    }
  }
  if (frames < 10 || frames > 100000) {
    std::fprintf(stderr, "--frames must be in [10, 100000]\n");
    return 2;
  }
  try {
    silbench::bench::SceneLoadOptions o;
    o.overrides = sets;
    const silbench::bench::TubeBenchConfig config = silbench::bench::LoadScene(scene, o);
    silbench::sim::TubeBenchRig rig(config.rig, config.seed);
    std::vector<silbench::SensorFrame> shots;
    for (int i = 0; i < frames; ++i) shots.push_back(rig.NextFrame().sensor);
    const auto detector = silbench::perception::MakeDetector(config.pipeline.detector);
    detector->Detect(shots.front());  // warm-up: first allocations, OpenCV's kernels
    std::vector<double> ms;
    std::size_t boxes = 0;
    for (const silbench::SensorFrame& f : shots) {
      const auto t0 = std::chrono::steady_clock::now();
      boxes += detector->Detect(f).size();
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    const silbench::benchmarks::FrameStats s = silbench::benchmarks::Summarise(ms);
    std::printf(
        "| detector | frame | frames | mean ms | p50 ms | p90 ms | p99 ms | max ms | boxes/frame "
        "|\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    std::printf("| %s | %dx%d | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                detector->Name().c_str(), shots.front().rgb.width, shots.front().rgb.height, frames,
                s.mean, s.p50, s.p90, s.p99, s.max, static_cast<double>(boxes) / frames);
  } catch (const silbench::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
