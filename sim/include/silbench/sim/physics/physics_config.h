// The fixed-step physics both benches share. Plain aggregate, SI units.
#pragma once

namespace silbench::sim {

struct PhysicsConfig {
  double rate_hz = 1000.0;  // fixed step rate, 240 .. 10000
  double gravity = 9.81;    // m/s^2, downwards (-z)

  void Validate() const;  // ConfigError (core/config_error.h): rate_hz, gravity
};

}  // namespace silbench::sim
