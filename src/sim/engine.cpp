#include "axisbench/sim/engine.hpp"

#include <LinearMath/btScalar.h>

namespace axisbench::sim {

std::string PhysicsEngine() {
  const int v = btGetVersion();
  return "Bullet " + std::to_string(v / 100) + "." + std::to_string(v % 100) +
         (sizeof(btScalar) == sizeof(double) ? ", double precision" : ", single precision");
}

}  // namespace axisbench::sim
