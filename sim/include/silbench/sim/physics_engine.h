// The physics engine both benches simulate with, for run records and reports.
#pragma once

#include <string>

namespace silbench::sim {

// The engine and its version, e.g. "Bullet 3.24".
std::string PhysicsEngineVersion();

}  // namespace silbench::sim
