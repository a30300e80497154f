#pragma once
// The physics engine a build runs on, as results record it.

#include <string>

namespace axisbench::sim {

// e.g. "Bullet 3.24, double precision": the version the headers of this build declare and the
// scalar type the harness was built with (AXISBENCH_BULLET_DOUBLE).
std::string PhysicsEngine();

}  // namespace axisbench::sim
