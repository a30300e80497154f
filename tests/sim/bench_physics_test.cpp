// The physics benchmark's plain Bullet loop steps the same world as the harness.
#include "axisbench/sim/bench_physics.hpp"

#include <gtest/gtest.h>

#include "bench_access.hpp"

namespace axisbench::sim {
namespace {

constexpr int kArmMotors = 6;     // UR5e joints
constexpr int kFingerMotors = 2;  // RG2 master finger and its mimic

TEST(BenchPhysics, PlainLoopReplaysTheHarnessMotionBitForBit) {
  PhysicsBenchOptions o;
  o.warmup_steps = 2;
  o.steps = 30;  // crosses a gripper close (every 20 steps), so the fingers move too
  o.repeats = 1;
  const PhysicsBenchResult r = BenchPhysics(o);
  EXPECT_TRUE(r.plain_matches_harness);
  EXPECT_EQ(r.num_motors, kArmMotors + kFingerMotors);
  EXPECT_GT(r.plain_control_steps_per_s, 0.0);
  EXPECT_DOUBLE_EQ(r.harness_over_plain, r.control_steps_per_s / r.plain_control_steps_per_s);
}

TEST(BenchPhysics, ReplayingOtherTargetsEndsElsewhere) {
  // The comparison in the benchmark can fail: replaying targets recorded from another motion
  // does not reach the harness's end state.
  World world(BenchScene(), BenchPlacement());
  std::vector<double> targets;
  BenchAccess::RecordMotorTargets(world, &targets);
  for (int i = 0; i < 5; ++i) world.Step(BenchAction(i));
  BenchAccess::RecordMotorTargets(world, nullptr);
  const int motors = BenchAccess::NumMotors(world);
  ASSERT_EQ(targets.size(), size_t{5} * world.substeps_per_control() * 2 * motors);
  const Eigen::VectorXd q_harness = world.ArmPositions();
  world.Reset();
  BenchAccess::ReplayMotorTargets(world, targets);
  EXPECT_EQ(world.ArmPositions(), q_harness);
  for (size_t i = 0; i < targets.size(); i += 2 * motors) targets[i] += 0.01;  // rad
  world.Reset();
  BenchAccess::ReplayMotorTargets(world, targets);
  EXPECT_NE(world.ArmPositions(), q_harness);
}

}  // namespace
}  // namespace axisbench::sim
