#include "axisbench/sim/bench_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "bench_access.hpp"

namespace axisbench::sim {

WorldSpec BenchScene(const PhysicsConfig& physics) {
  WorldSpec spec;
  spec.physics = physics;
  ObjectSpec cube;
  cube.name = "cube";
  ObjectSpec can;
  can.name = "can";
  can.shape = ObjectShape::kCylinder;
  can.size = {0.03, 0.03, 0.08};
  ObjectSpec bowl;
  bowl.name = "bowl";
  bowl.shape = ObjectShape::kBowl;
  bowl.size = {0.07, 0.006, 0.05};
  spec.objects = {cube, can, bowl};
  return spec;
}

Placement BenchPlacement() {
  Placement p;
  p.objects = {{{0.45, 0.0}, 0.0}, {{0.55, 0.15}, 0.0}, {{0.5, -0.2}, 0.0}};  // cube, can, bowl
  return p;
}

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// What the plain loop must reproduce: joints, fingers and objects.
std::vector<double> PhysicalState(const World& world) {
  std::vector<double> s;
  const auto append = [&](const auto& m) { s.insert(s.end(), m.data(), m.data() + m.size()); };
  append(world.ArmPositions());
  append(world.ArmVelocities());
  append(world.FingerPositions());
  for (int i = 0; i < world.num_objects(); ++i) append(world.ObjectPose(i).matrix());
  return s;
}

}  // namespace

Action BenchAction(int step) {
  const double w = 2 * M_PI / 40;
  Action a = Action::Zero();
  a[0] = -0.06 * w * std::sin(w * step);
  a[1] = 0.06 * w * std::cos(w * step);
  a[2] = (step / 40) % 2 == 0 ? -0.004 : 0.004;
  a[6] = (step / 20) % 2 == 0 ? -1.0 : 1.0;
  return a;
}

PhysicsBenchResult BenchPhysics(const PhysicsBenchOptions& options) {
  World world(BenchScene(options.physics), BenchPlacement());
  for (int i = 0; i < options.warmup_steps; ++i) world.Step(BenchAction(i));
  // The motor targets of the timed motion, recorded once outside the timing.
  std::vector<double> targets;
  world.Reset();
  BenchAccess::RecordMotorTargets(world, &targets);
  for (int i = 0; i < options.steps; ++i) world.Step(BenchAction(i));
  BenchAccess::RecordMotorTargets(world, nullptr);
  const std::vector<double> harness_end = PhysicalState(world);
  world.Reset();
  BenchAccess::ReplayMotorTargets(world, targets);
  PhysicsBenchResult result;
  result.plain_matches_harness = PhysicalState(world) == harness_end;

  std::vector<double> harness_rates, plain_rates;
  for (int r = 0; r < options.repeats; ++r) {
    world.Reset();
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < options.steps; ++i) world.Step(BenchAction(i));
    harness_rates.push_back(options.steps / Seconds(t0));
    world.Reset();
    t0 = std::chrono::steady_clock::now();
    BenchAccess::ReplayMotorTargets(world, targets);
    plain_rates.push_back(options.steps / Seconds(t0));
  }
  result.control_steps_per_s = Median(harness_rates);
  result.plain_control_steps_per_s = Median(plain_rates);
  result.harness_over_plain = result.control_steps_per_s / result.plain_control_steps_per_s;
  result.physics_steps_per_s = result.control_steps_per_s * world.substeps_per_control();
  result.realtime_factor = result.control_steps_per_s * world.control_period();
  result.num_objects = world.num_objects();
  result.num_motors = BenchAccess::NumMotors(world);
  result.options = options;
  return result;
}

}  // namespace axisbench::sim
