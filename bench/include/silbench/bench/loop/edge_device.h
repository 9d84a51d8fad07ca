// The emulated edge device that runs the perception stack on the bench (paper 004: a Jetson
// Orin NX, ~32.5 ms a frame): each frame takes the modelled processing time (latency plus
// uniform jitter, seeded per run); a frame whose time exceeds the budget is dropped, as on the
// device. Results of a processed frame are out at capture time + processing time.
#pragma once

#include <cstdint>
#include <random>

#include "silbench/core/sim_time.h"

namespace silbench::bench {

struct EdgeDeviceConfig {    // the scene's perception.device section
  double latency_ms = 32.5;  // modelled processing time per frame; events are stamped after it
  double jitter_ms = 0.0;    // uniform, full width, per frame
  double budget_ms = 33.3;   // a frame whose processing time exceeds this is dropped

  void Validate() const;  // ConfigError: latency_ms, jitter_ms, budget_ms
};

// What the device does with one frame.
struct DeviceSlot {
  bool processed = false;
  SimTime t_event = -1;  // when its results are out; -1 for a dropped frame
};

class EdgeDevice {
 public:
  // An invalid config is a bug: std::logic_error (RequireValid).
  EdgeDevice(const EdgeDeviceConfig& config, std::uint64_t run_seed);
  DeviceSlot Schedule(SimTime t_capture);  // draws the frame's processing time

  // Measured timing (perception.external.timing: measured): a frame is processed when the device
  // is idle at its capture; its results are out after the external process's wall time, and the
  // frames captured until then are dropped (the device is busy). The budget does not apply.
  bool Idle(SimTime t_capture) const { return t_capture >= busy_until_; }
  // wall_ms: the process's wall time for the frame, in milliseconds; not checked.
  SimTime Complete(SimTime t_capture, double wall_ms);  // the results' time; busy until then

 private:
  SimTime busy_until_ = 0;
  EdgeDeviceConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> jitter_;
};

}  // namespace silbench::bench
