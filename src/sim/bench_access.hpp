#pragma once
// Benchmark-only access to a World's joint motors, for `bench physics` (bench_physics.cpp) and
// its test: not part of World's public API, so users of World do not see it.

#include <span>
#include <vector>

#include "axisbench/sim/world.hpp"

namespace axisbench::sim {

struct BenchAccess {
  // With `log` non-null, every physics substep that world.Step() runs first appends the
  // position and velocity target of each joint motor (arm, then fingers: 2 * NumMotors()
  // values) to *log; null stops recording.
  static void RecordMotorTargets(World& world, std::vector<double>* log);
  // Steps the world's Bullet world with the logged targets and nothing else of the harness
  // (no IK, no clamping, no interpolation): the plain Bullet loop the harness is measured
  // against. From the same start it reaches the same joint positions and velocities and
  // object poses bit for bit (the controller's own state, q targets and TCP target, stays put).
  static void ReplayMotorTargets(World& world, std::span<const double> log);
  static int NumMotors(const World& world);
};

}  // namespace axisbench::sim
