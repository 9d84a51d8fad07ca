#include "silbench/bench/loop/edge_device.h"

#include <cmath>

#include "silbench/core/config_error.h"
#include "silbench/core/random.h"

namespace silbench::bench {
namespace {

constexpr std::uint64_t kDeviceStream = 0x64657669;  // "devi"

}  // namespace

void EdgeDeviceConfig::Validate() const {
  check::InRange("latency_ms", latency_ms, 0.0, 10000.0);
  check::InRange("jitter_ms", jitter_ms, 0.0, 2.0 * latency_ms);
  check::Positive("budget_ms", budget_ms, 10000.0);
}

EdgeDevice::EdgeDevice(const EdgeDeviceConfig& config, std::uint64_t run_seed)
    : config_(RequireValid(config, "EdgeDeviceConfig")),
      rng_(StreamSeed(run_seed, kDeviceStream)),
      jitter_(-0.5 * config.jitter_ms, 0.5 * config.jitter_ms) {}

DeviceSlot EdgeDevice::Schedule(SimTime t_capture) {
  const double processing_ms = config_.latency_ms + (config_.jitter_ms > 0.0 ? jitter_(rng_) : 0.0);
  if (processing_ms > config_.budget_ms) return {false, -1};
  return {true, t_capture + static_cast<SimTime>(std::llround(processing_ms * 1e6))};
}

SimTime EdgeDevice::Complete(SimTime t_capture, double wall_ms) {
  busy_until_ = t_capture + static_cast<SimTime>(std::llround(wall_ms * 1e6));
  return busy_until_;
}

}  // namespace silbench::bench
