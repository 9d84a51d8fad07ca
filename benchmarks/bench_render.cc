// Benchmark: physics + render of the tube bench per camera frame (RGB + depth + instance ids,
// noise on), with motion blur off and on (the scene's method, or integrate and fast: the
// sub-frames and the one-render blur of docs/error_sources.md); with --perception also the stack of
// `silbench run` (the scene's perception::TriggerPipeline: detector -> ByteTrack -> PTA) on every
// frame. Prints per-frame wall-time percentiles.
//
// Usage: silbench_bench_render [--frames N] [--blur off|on|both|integrate|fast|all] [--perception]
// [--scene FILE]
//                              [--set k=v ...]
// For the one-core figure run it as `taskset -c 0 silbench_bench_render`.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "frame_stats.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/perception/trigger_pipeline.h"
#include "silbench/sim/tube_bench_rig.h"

namespace {

struct Options {
  int frames = 300;
  std::string scene = SILBENCH_SOURCE_DIR "/scenes/tube_bench.yaml";
  std::vector<std::string> sets;
  std::string blur_modes = "both";
  bool with_perception = false;
};

// The command line into *o; the exit status when it says to stop (usage, a bad value).
std::optional<int> ParseOptions(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc)
      o->frames = std::atoi(argv[++i]);
    else if (a == "--scene" && i + 1 < argc)
      o->scene = argv[++i];
    else if (a == "--blur" && i + 1 < argc)
      o->blur_modes = argv[++i];
    else if (a == "--set" && i + 1 < argc)
      o->sets.push_back(argv[++i]);
    else if (a == "--perception")
      o->with_perception = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--frames N] [--blur off|on|both|integrate|fast|all] [--perception] "
                   "[--scene FILE] "
                   "[--set k=v ...]\n",
                   argv[0]);
      return a == "--help" ? 0 : 2;
    }
  }
  const std::string& b = o->blur_modes;
  if (b != "off" && b != "on" && b != "both" && b != "integrate" && b != "fast" && b != "all") {
    std::fprintf(stderr, "--blur must be off, on, both, integrate, fast or all\n");
    return 2;
  }
  if (o->frames < 10) {
    std::fprintf(stderr, "--frames must be >= 10\n");
    return 2;
  }
  return std::nullopt;
}

// One blur mode (a camera.motion_blur value: false, true, integrate, fast): its table row on
// stdout, the stages' means on stderr; 1 when a frame came without pixels.
int BenchBlurMode(const Options& opt, const char* blur) {
  const int frames = opt.frames;
  const bool with_perception = opt.with_perception;
  silbench::bench::SceneLoadOptions o;
  o.overrides = opt.sets;
  o.overrides.push_back(std::string("camera.motion_blur=") + blur);
  const silbench::bench::TubeBenchConfig config = silbench::bench::LoadScene(opt.scene, o);
  silbench::sim::TubeBenchRig rig(config.rig, config.seed);
  silbench::perception::TriggerPipeline pipeline(
      config.pipeline, silbench::bench::PipelineCameraOf(config.rig.camera));
  rig.NextFrame();  // warm-up: shaders, first physics span up to the first frame
  std::vector<double> ms;
  const silbench::sim::RigTiming before = rig.timing();
  double detect_s = 0.0, decide_s = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const silbench::sim::RigFrame f = rig.NextFrame();
    if (with_perception) {
      const auto d0 = std::chrono::steady_clock::now();
      const silbench::perception::DetectedFrame seen = pipeline.Detect(f.sensor);
      const auto d1 = std::chrono::steady_clock::now();
      pipeline.Decide(seen, f.sensor.t_capture);
      detect_s += std::chrono::duration<double>(d1 - d0).count();
      decide_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - d1).count();
    }
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (f.sensor.rgb.empty()) return 1;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const silbench::benchmarks::FrameStats s = silbench::benchmarks::Summarise(ms);
  std::printf("| %s (%d sub-frames) | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f |\n",
              std::strcmp(blur, "true") == 0    ? "on"
              : std::strcmp(blur, "false") == 0 ? "off"
                                                : blur,
              rig.BlurSubframes(), frames, s.mean, s.p50, s.p90, s.p99, s.max, frames / wall);
  const silbench::sim::RigTiming& t = rig.timing();
  const double per = 1e3 / frames;
  std::fprintf(stderr,
               "  mean ms per frame: physics %.2f | capture draw + read %.2f | blur "
               "sub-frames %.2f | lens warp + copies %.2f | exposure + noise %.2f | truth "
               "%.2f | detector %.2f | tracker + PTA %.2f; %lld of the frames drawn whole\n",
               per * (t.physics_s - before.physics_s), per * (t.capture_s - before.capture_s),
               per * (t.blur_s - before.blur_s), per * (t.lens_s - before.lens_s),
               per * (t.noise_s - before.noise_s), per * (t.truth_s - before.truth_s),
               per * detect_s, per * decide_s,
               static_cast<long long>(t.whole_frames - before.whole_frames));
  if (std::strcmp(blur, "false") == 0) {
    std::fprintf(stderr, "renderer: %s; %zu triangles in the last frame\n",
                 rig.RendererDescription().c_str(), rig.SceneTriangleCount());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Every frame allocates a few MB of images; keep freed blocks in the heap instead of
  // returning them to the kernel each time (page faults cost ~2 ms a frame otherwise).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  Options opt;
  if (const std::optional<int> stop = ParseOptions(argc, argv, &opt)) return *stop;
  std::printf(
      "| blur | frames | mean ms | p50 ms | p90 ms | p99 ms | max ms | frames/s (1/mean) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  try {
    const std::string& m = opt.blur_modes;
    std::vector<const char*> modes;
    if (m == "off" || m == "both" || m == "all") modes.push_back("false");
    if (m == "on" || m == "both") modes.push_back("true");
    if (m == "integrate" || m == "all") modes.push_back("integrate");
    if (m == "fast" || m == "all") modes.push_back("fast");
    for (const char* blur : modes)
      if (BenchBlurMode(opt, blur) != 0) return 1;
  } catch (const silbench::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
