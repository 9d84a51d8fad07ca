// Simulation time: an integer count of nanoseconds on the simulation clock.
// Nothing in SILBench reads the wall clock to decide a result; every stamp is a SimTime.
#pragma once

#include <cmath>
#include <cstdint>

namespace silbench {

using SimTime = std::int64_t;  // nanoseconds since the start of the run

constexpr SimTime kNsPerSecond = 1'000'000'000;

// Seconds -> SimTime, rounded to the nearest nanosecond. Checks nothing: a NaN or a value
// beyond about ±292 years gives an unspecified stamp (std::llround's domain error).
inline SimTime SecondsToSimTime(double seconds) {
  return static_cast<SimTime>(std::llround(seconds * 1e9));
}
inline double SimTimeToSeconds(SimTime t) { return static_cast<double>(t) * 1e-9; }

// Time of tick `k` of a clock running at `rate_hz`, rounded to the nanosecond without drift.
// rate_hz must be positive and finite; not checked here.
inline SimTime TickTime(std::int64_t k, double rate_hz) {
  return static_cast<SimTime>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

}  // namespace silbench
