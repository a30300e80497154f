#include "axisbench/sim/bench_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace axisbench::sim {

WorldSpec BenchScene(const PhysicsConfig& physics) {
  WorldSpec spec;
  spec.physics = physics;
  ObjectSpec cube;
  cube.name = "cube";
  cube.xy = {0.45, 0.0};
  ObjectSpec can;
  can.name = "can";
  can.shape = ObjectShape::kCylinder;
  can.size = {0.03, 0.03, 0.08};
  can.xy = {0.55, 0.15};
  ObjectSpec bowl;
  bowl.name = "bowl";
  bowl.shape = ObjectShape::kBowl;
  bowl.size = {0.07, 0.006, 0.05};
  bowl.xy = {0.5, -0.2};
  spec.objects = {cube, can, bowl};
  return spec;
}

namespace {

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
  World world(BenchScene(options.physics));
  for (int i = 0; i < options.warmup_steps; ++i) world.Step(BenchAction(i));
  std::vector<double> rates;
  for (int r = 0; r < options.repeats; ++r) {
    world.Reset();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < options.steps; ++i) world.Step(BenchAction(i));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(options.steps / s);
  }
  std::sort(rates.begin(), rates.end());
  PhysicsBenchResult result;
  result.control_steps_per_s = rates[rates.size() / 2];
  result.physics_steps_per_s = result.control_steps_per_s * world.substeps_per_control();
  result.realtime_factor = result.control_steps_per_s * world.control_period();
  result.num_objects = world.num_objects();
  result.options = options;
  return result;
}

}  // namespace axisbench::sim
