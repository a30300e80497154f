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
  double control_steps_per_s = 0.0;  // median over repeats, through World::Step (the harness)
  double physics_steps_per_s = 0.0;  // control_steps_per_s * substeps per control step
  double realtime_factor = 0.0;      // simulated seconds per wall-clock second
  // The same motion as a plain Bullet loop in the same world (BenchAccess::ReplayMotorTargets: the
  // recorded motor targets set, stepSimulation, nothing else), median over the same repeats.
  double plain_control_steps_per_s = 0.0;
  double harness_over_plain = 0.0;  // control_steps_per_s / plain_control_steps_per_s
  // The plain loop reached the harness's joint state and object poses bit for bit: it stepped
  // the same world with the same motors and constraints.
  bool plain_matches_harness = false;
  int num_objects = 0;
  int num_motors = 0;
  PhysicsBenchOptions options;
};

// The benchmark scene: robot, table, a cube, a cylinder and a bowl; and where they stand.
WorldSpec BenchScene(const PhysicsConfig& physics = {});
Placement BenchPlacement();

// Action `step` of the benchmark motion: a 6 cm TCP circle every 40 control steps, descending
// and rising on alternate laps, the gripper closing and opening every 20 steps.
Action BenchAction(int step);

// Runs a scripted motion (a TCP circle with the gripper opening and closing) on one thread,
// through the harness and as the plain Bullet loop, alternating the two in each repeat.
PhysicsBenchResult BenchPhysics(const PhysicsBenchOptions& options = {});

}  // namespace axisbench::sim
