#include "silbench/sim/physics_engine.h"

#include <LinearMath/btScalar.h>

namespace silbench::sim {

std::string PhysicsEngineVersion() {
  const int v = btGetVersion();
  return "Bullet " + std::to_string(v / 100) + "." + std::to_string(v % 100);
}

}  // namespace silbench::sim
