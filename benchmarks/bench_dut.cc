// Benchmark: the device-under-test protocol's own cost per frame (docs/dut_protocol.md): a
// client that answers at once (dut_echo_client, or --command ARGV...) is sent rendered-size
// frames (848 x 480 RGB + depth by default) and each frame's exchange is timed, from its first
// byte written to its reply parsed: the header, the depth conversion to uint16 mm, 2.03 MB
// through the pipe and the client's read of it, its reply and the JSON parse. Prints per-frame
// wall-time percentiles.
//
// Usage: silbench_bench_dut [--frames N] [--width W --height H] [--command ARGV...]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "frame_stats.h"
#include "silbench/perception/external/external_stack.h"

int main(int argc, char** argv) {
  int frames = 1000, width = 848, height = 480;
  std::vector<std::string> command = {SILBENCH_DUT_ECHO};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--width" && i + 1 < argc) {
      width = std::atoi(argv[++i]);
    } else if (a == "--height" && i + 1 < argc) {
      height = std::atoi(argv[++i]);
    } else if (a == "--command" && i + 1 < argc) {
      command.assign(argv + i + 1, argv + argc);
      break;
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--width W --height H] [--command ARGV...]\n",
                   argv[0]);
      return a == "--help" ? 0 : 2;
    }
  }
  if (frames < 10 || frames > 1000000 || width < 16 || width > 8192 || height < 16 ||
      height > 8192) {
    std::fprintf(stderr, "--frames in [10, 1e6], --width/--height in [16, 8192]\n");
    return 2;
  }
  using namespace silbench;
  SensorFrame f;
  f.rgb = ImageRgb8(width, height, 3);
  f.depth = DepthImage(width, height, 1);
  for (std::size_t i = 0; i < f.rgb.data.size(); ++i) f.rgb.data[i] = (i * 13) & 0xff;
  for (std::size_t i = 0; i < f.depth.data.size(); ++i)
    f.depth.data[i] = 0.3f + 1e-5f * (i % 70000);
  f.camera.intrinsics = {width, height, 0.5 * width, 0.5 * width, 0.5 * width, 0.5 * height, {}};
  perception::ExternalStackConfig c;
  c.command = command;
  c.timeout_ms = 10000;
  perception::DutClient client(c, {"run", 30.0, perception::CentreVerticalLine(width, height)});
  std::vector<double> ms;
  try {
    for (int i = 0; i < frames + 10; ++i) {
      f.index = i;
      f.t_capture = i * 33'333'333LL;
      const perception::DutReply r = client.Exchange(f);
      if (i >= 10) ms.push_back(r.wall_ms);  // the first ten: start-up and page faults
    }
  } catch (const perception::DutError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::vector<double> depth_ms;
  std::vector<std::uint16_t> mm;
  for (int i = 0; i < 200; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    perception::DepthToMillimetres(f.depth, &mm);
    depth_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::fprintf(stderr, "depth to uint16 mm alone: %.3f ms mean\n",
               benchmarks::Summarise(depth_ms).mean);
  const benchmarks::FrameStats s = benchmarks::Summarise(ms);
  std::printf(
      "| client | frame | MB/frame | frames | mean ms | p50 ms | p90 ms | p99 ms | max ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %s | %dx%d RGB-D | %.2f | %d | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
              client.name().c_str(), width, height, (64.0 + width * height * 5.0) / 1e6, frames,
              s.mean, s.p50, s.p90, s.p99, s.max);
  return 0;
}
