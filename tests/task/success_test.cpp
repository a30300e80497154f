#include "axisbench/task/success.hpp"

#include <gtest/gtest.h>

#include "expert_episode.hpp"

#include "axisbench/sim/motion.hpp"
#include "axisbench/task/predicates.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using testing::Shipped;

constexpr double kAboveOrBelow = 0.01;  // m, how far past a threshold the tests go

sim::World DefaultWorld(const TaskSpec& task) {
  return sim::World(MakeWorldSpec(task), SimPlacement(task, DefaultPlacement(task)));
}

// Pose of object `i` resting upright at `xy` with its bottom at `bottom_z`.
core::Pose RestingAt(const sim::World& w, int i, const Eigen::Vector2d& xy, double bottom_z) {
  core::Pose X = core::Pose::Identity();
  X.translation() << xy, bottom_z + w.object_geometry(i).com_height;
  return X;
}

// Closes the gripper slowly (one control step per increment), as the expert does.
void CloseSlowly(sim::World& w, int steps) {
  for (int k = 1; k <= steps; ++k) sim::HoldFor(w, 1, -1.0 + 2.0 * k / steps);
}

TEST(SuccessTest, ContactNeedsTheGripperOnTheObject) {
  const TaskSpec task = Shipped("pick_up_bowl");
  sim::World w = DefaultWorld(task);
  EXPECT_FALSE(Success(task, w));
  // Closing on empty table space beside the bowl is no contact.
  const Eigen::Vector3d p_bowl = w.ObjectPose(0).translation();
  sim::MoveTcpTo(w, p_bowl + Eigen::Vector3d(-0.15, 0, 0.01), -1.0, 0.02, 0.002, 100);
  CloseSlowly(w, 8);
  EXPECT_FALSE(Success(task, w));
  const ExpertEpisode ep = RunExpertEpisode(task, w, 0);
  EXPECT_TRUE(ep.success);
  EXPECT_TRUE(Success(task, w));
}

TEST(SuccessTest, LiftNeedsHeightAndContact) {
  TaskSpec task = Shipped("pick_up_bowl_lift");
  sim::World w = DefaultWorld(task);
  EXPECT_FALSE(Success(task, w));
  const double rest_z = w.ObjectPose(0).translation().z();
  core::Pose X = w.ObjectPose(0);
  X.translation().z() = rest_z + task.success.Params<LiftParams>().height + kAboveOrBelow;
  w.SetObjectPose(0, X);
  EXPECT_FALSE(Success(task, w)) << "high enough but not held";
  task.success.Params<LiftParams>().require_contact = false;
  EXPECT_TRUE(Success(task, w));
  X.translation().z() = rest_z + task.success.Params<LiftParams>().height - kAboveOrBelow;
  w.SetObjectPose(0, X);
  EXPECT_FALSE(Success(task, w)) << "not high enough";

  task.success.Params<LiftParams>().require_contact = true;
  sim::World fresh = DefaultWorld(task);
  const ExpertEpisode ep = RunExpertEpisode(task, fresh, 0);
  EXPECT_TRUE(ep.success);
  EXPECT_TRUE(Success(task, fresh));
  EXPECT_GE(fresh.ObjectPose(0).translation().z() - rest_z,
            task.success.Params<LiftParams>().height);
}

TEST(SuccessTest, PlaceNeedsFootprintRestAndRelease) {
  const TaskSpec task = Shipped("pick_place_bowl");
  sim::World w = DefaultWorld(task);
  const int bowl = w.ObjectIndex("bowl"), plate = w.ObjectIndex("plate");
  EXPECT_FALSE(Success(task, w)) << "bowl at its start";
  const Eigen::Vector3d p_plate = w.ObjectPose(plate).translation();
  const double plate_top = w.spec().table.top_z() + task.objects[plate].spec.size.z();
  w.SetObjectPose(bowl, RestingAt(w, bowl, p_plate.head<2>(), plate_top));
  EXPECT_TRUE(Success(task, w)) << "resting on the plate, released";

  // Beside the plate, on the table.
  const double plate_r = task.objects[plate].spec.size.x();
  w.SetObjectPose(
      bowl, RestingAt(w, bowl, p_plate.head<2>() + Eigen::Vector2d(0, plate_r + kAboveOrBelow),
                      w.spec().table.top_z()));
  EXPECT_FALSE(Success(task, w)) << "outside the footprint";

  // Falling onto the plate: over the footprint but not at rest.
  w.SetObjectPose(bowl, RestingAt(w, bowl, p_plate.head<2>(), plate_top + 0.05));
  w.StepPhysics(40);  // 80 ms of free fall: about 0.8 m/s
  EXPECT_GT(w.ObjectLinearVelocity(bowl).norm(), task.success.Params<PlaceParams>().max_speed);
  EXPECT_FALSE(Success(task, w)) << "still moving";
}

TEST(SuccessTest, PlaceIsNotSuccessWhileTheGripperHoldsTheObject) {
  const TaskSpec task = Shipped("pick_place_bowl");
  sim::World w = DefaultWorld(task);
  const int bowl = w.ObjectIndex("bowl"), plate = w.ObjectIndex("plate");
  const Eigen::Vector3d p_plate = w.ObjectPose(plate).translation();
  const double plate_top = w.spec().table.top_z() + task.objects[plate].spec.size.z();
  w.SetObjectPose(bowl, RestingAt(w, bowl, p_plate.head<2>(), plate_top));
  const Eigen::Vector3d p_grasp = w.ObjectPose(bowl).translation() + Eigen::Vector3d(0, 0, 0.005);
  sim::MoveTcpTo(w, p_grasp + Eigen::Vector3d(0, 0, 0.1), -1.0, 0.02, 0.002, 100);
  sim::MoveTcpTo(w, p_grasp, -1.0, 0.01, 0.002, 100);
  CloseSlowly(w, 8);
  ASSERT_TRUE(w.Touching(sim::BodyRef::Object(bowl), sim::BodyRef::Gripper()));
  EXPECT_FALSE(Success(task, w)) << "held on the plate";
  sim::HoldFor(w, 5, -1.0);
  sim::MoveTcpTo(w, p_grasp + Eigen::Vector3d(0, 0, 0.1), -1.0, 0.02, 0.002, 100);
  EXPECT_TRUE(Success(task, w)) << "released on the plate";
}

TEST(SuccessTest, BoxTargetFootprintIsItsRotatedRectangleShrunkByTheMargin) {
  TaskSpec task;
  task.name = "box_footprint";
  TaskObject cube, tray;
  cube.spec.name = "cube";
  cube.spec.size = Eigen::Vector3d::Constant(0.03);
  cube.spawn.default_xy = Eigen::Vector2d(0.4, 0.3);
  tray.spec.name = "tray";
  tray.spec.size = Eigen::Vector3d(0.20, 0.10, 0.02);  // 20 cm along its x, 10 cm along its y
  tray.spec.fixed = true;
  tray.spawn.default_xy = Eigen::Vector2d(0.5, 0.0);
  tray.spawn.default_yaw_deg = 90.0;  // its x along world y
  task.objects = {cube, tray};
  task.success = MakeSuccess("place", PlaceParams{.object = "cube", .target = "tray"});
  sim::World w = DefaultWorld(task);
  const double top = w.spec().table.top_z() + tray.spec.size.z();
  const Eigen::Vector2d centre(0.5, 0.0);
  // 8 cm along the tray's x (world y): inside its 10 cm half length.
  w.SetObjectPose(0, RestingAt(w, 0, centre + Eigen::Vector2d(0, 0.08), top));
  EXPECT_TRUE(Success(task, w));
  // 8 cm along the tray's y (world x): outside its 5 cm half width.
  w.SetObjectPose(0, RestingAt(w, 0, centre + Eigen::Vector2d(0.08, 0), top));
  EXPECT_FALSE(Success(task, w));
  // A margin of 3 cm shrinks the half length to 7 cm.
  task.success.Params<PlaceParams>().footprint_margin = 0.03;
  w.SetObjectPose(0, RestingAt(w, 0, centre + Eigen::Vector2d(0, 0.08), top));
  EXPECT_FALSE(Success(task, w));
}

TEST(SuccessTest, JointNeedsTheMinimumPosition) {
  const TaskSpec task = Shipped("open_drawer");
  sim::World w = DefaultWorld(task);
  EXPECT_FALSE(Success(task, w));
  w.SetArticulatedJointPosition(0, task.success.Params<JointParams>().joint,
                                task.success.Params<JointParams>().min_position - kAboveOrBelow);
  EXPECT_FALSE(Success(task, w));
  w.SetArticulatedJointPosition(0, task.success.Params<JointParams>().joint,
                                task.success.Params<JointParams>().min_position + kAboveOrBelow);
  EXPECT_TRUE(Success(task, w));
}

TEST(SuccessTrackerTest, NeedsHoldStepsInARowThenLatches) {
  TaskSpec task = Shipped("open_drawer");
  task.success.hold_steps = 3;
  sim::World w = DefaultWorld(task);
  SuccessTracker tracker(task);
  const double open = task.success.Params<JointParams>().min_position + kAboveOrBelow;
  const double shut = task.success.Params<JointParams>().min_position - kAboveOrBelow;
  for (double q : {open, open, shut, open, open}) {
    w.SetArticulatedJointPosition(0, task.success.Params<JointParams>().joint, q);
    EXPECT_FALSE(tracker.Update(w));
  }
  EXPECT_EQ(tracker.consecutive(), 2);
  w.SetArticulatedJointPosition(0, task.success.Params<JointParams>().joint, open);
  EXPECT_TRUE(tracker.Update(w));
  EXPECT_EQ(tracker.success_step(), 5);
  w.SetArticulatedJointPosition(0, task.success.Params<JointParams>().joint, shut);
  EXPECT_TRUE(tracker.Update(w)) << "latched";
  EXPECT_EQ(tracker.success_step(), 5);
}

}  // namespace
}  // namespace axisbench::task
