// Per-frame wall-time percentiles for the benchmarks.
#pragma once

#include <algorithm>
#include <vector>

namespace silbench::benchmarks {

struct FrameStats {
  double mean, p50, p90, p99, max;
};

inline FrameStats Summarise(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  auto pct = [&](double p) {
    const std::size_t i =
        std::min(ms.size() - 1, static_cast<std::size_t>(p * (ms.size() - 1) + 0.5));
    return ms[i];
  };
  double sum = 0;
  for (double v : ms) sum += v;
  return {sum / ms.size(), pct(0.5), pct(0.9), pct(0.99), ms.back()};
}

}  // namespace silbench::benchmarks
