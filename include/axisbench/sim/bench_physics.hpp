#pragma once
// The physics benchmark: control steps per second for the robot, the table and three objects.

#include "axisbench/sim/world.hpp"

namespace axisbench::sim {

struct PhysicsBenchOptions {
  int warmup_steps = 20;
  int steps = 200;  // control steps per repeat
  int repeats = 5;
  PhysicsConfig physics;  // rates and solver iterations under test
};

struct PhysicsBenchResult {
  double control_steps_per_s = 0.0;  // median over repeats
  double physics_steps_per_s = 0.0;  // control_steps_per_s * substeps per control step
  double realtime_factor = 0.0;      // simulated seconds per wall-clock second
  int num_objects = 0;
  PhysicsBenchOptions options;
};

// The benchmark scene: robot, table, a cube, a cylinder and a bowl.
WorldSpec BenchScene(const PhysicsConfig& physics = {});

// Action `step` of the benchmark motion: a 6 cm TCP circle every 40 control steps, descending
// and rising on alternate laps, the gripper closing and opening every 20 steps.
Action BenchAction(int step);

// Runs a scripted motion (a TCP circle with the gripper opening and closing) on one thread.
PhysicsBenchResult BenchPhysics(const PhysicsBenchOptions& options = {});

}  // namespace axisbench::sim
