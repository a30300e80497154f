// Labelled states for the upright, inside, cover, all and released-joint predicates: each state
// the issue names as a failure reads as failure, and the matching success state as success.
#include <gtest/gtest.h>

#include <cmath>

#include "axisbench/sim/motion.hpp"
#include "axisbench/task/predicates.hpp"
#include "axisbench/task/success.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using testing::Shipped;

constexpr double kAreaTolerance = 1e-12;      // m^2, closed-form disc overlaps
constexpr double kJointHoldTolerance = 0.01;  // rad a released knob may creep in 1 s

sim::World DefaultWorld(const TaskSpec& task) {
  return sim::World(MakeWorldSpec(task), SimPlacement(task, DefaultPlacement(task)));
}

// Pose of object `i` upright at `xy` (yaw 0) with its lowest point at `bottom_z`, tilted by
// `tilt` rad about world x through its centre of mass.
core::Pose UprightAt(const sim::World& w, int i, const Eigen::Vector2d& xy, double bottom_z,
                     double tilt = 0.0) {
  core::Pose X = core::Pose::Identity();
  X.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation() << xy, bottom_z + w.object_geometry(i).com_height;
  return X;
}

void CloseSlowly(sim::World& w, int steps) {
  for (int k = 1; k <= steps; ++k) sim::HoldFor(w, 1, -1.0 + 2.0 * k / steps);
}

TEST(DiscOverlapTest, MatchesClosedForms) {
  const double r = 0.05;
  EXPECT_NEAR(DiscOverlapArea(r, r, 0.0), M_PI * r * r, kAreaTolerance);
  EXPECT_NEAR(DiscOverlapArea(0.08, 0.05, 0.01), M_PI * 0.05 * 0.05, kAreaTolerance)
      << "the smaller disc inside the larger";
  EXPECT_EQ(DiscOverlapArea(r, r, 2 * r + 1e-6), 0.0);
  // Two equal discs one radius apart: r^2 (2 pi / 3 - sqrt(3) / 2).
  EXPECT_NEAR(DiscOverlapArea(r, r, r), r * r * (2 * M_PI / 3 - std::sqrt(3.0) / 2),
              kAreaTolerance);
  // Symmetric in the two radii.
  EXPECT_NEAR(DiscOverlapArea(0.07, 0.04, 0.06), DiscOverlapArea(0.04, 0.07, 0.06), kAreaTolerance);
}

class CoverTest : public ::testing::Test {
 protected:
  TaskSpec task = Shipped("close_pot");
  sim::World w = DefaultWorld(task);
  int pot = w.ObjectIndex("pot"), lid = w.ObjectIndex("lid");
  Eigen::Vector2d pot_xy = w.ObjectPose(pot).translation().head<2>();
  double rim = w.spec().table.top_z() + task.objects[pot].spec.size.z();
  double opening = task.objects[pot].spec.size.x() - task.objects[pot].spec.size.y();
};

TEST_F(CoverTest, SeatedCentredLidSucceeds) {
  EXPECT_FALSE(Success(task, w)) << "lid at its start";
  w.SetObjectPose(lid, UprightAt(w, lid, pot_xy, rim));
  EXPECT_NEAR(CoveredFraction(w, lid, pot), 1.0, 1e-9);
  EXPECT_TRUE(Success(task, w));
}

TEST_F(CoverTest, LidHalfOffThePotFails) {
  // Centre over the rim: about 40 % of the opening covered, flat at rim height...
  w.SetObjectPose(lid, UprightAt(w, lid, pot_xy + Eigen::Vector2d(0, opening), rim));
  EXPECT_LT(CoveredFraction(w, lid, pot), task.success.Params<CoverParams>().min_fraction);
  EXPECT_FALSE(Success(task, w));
  // ... and where physics leaves it from there.
  w.StepPhysics(500);
  EXPECT_FALSE(Success(task, w)) << "covered " << CoveredFraction(w, lid, pot);
}

TEST_F(CoverTest, CentreDistanceAloneIsNotEnough) {
  // 3 cm off centre covers most of the opening; 6 cm leaves more than 30 % of it open, although
  // the lid's centre is still well inside the opening.
  w.SetObjectPose(lid, UprightAt(w, lid, pot_xy + Eigen::Vector2d(0.03, 0), rim));
  EXPECT_GE(CoveredFraction(w, lid, pot), task.success.Params<CoverParams>().min_fraction);
  EXPECT_TRUE(Success(task, w));
  w.SetObjectPose(lid, UprightAt(w, lid, pot_xy + Eigen::Vector2d(0.06, 0), rim));
  EXPECT_LT(0.06, opening);
  EXPECT_LT(CoveredFraction(w, lid, pot), task.success.Params<CoverParams>().min_fraction);
  EXPECT_FALSE(Success(task, w));
}

TEST_F(CoverTest, TiltedOrFloatingLidFails) {
  const double tilt = (task.success.Params<CoverParams>().max_tilt_deg + 5) * M_PI / 180;
  w.SetObjectPose(lid, UprightAt(w, lid, pot_xy, rim, tilt));
  EXPECT_FALSE(Success(task, w)) << "tilted";
  w.SetObjectPose(
      lid, UprightAt(w, lid, pot_xy, rim + task.success.Params<CoverParams>().max_gap + 0.01));
  EXPECT_FALSE(Success(task, w)) << "above the rim, not seated";
  w.SetObjectPose(lid,
                  UprightAt(w, lid, pot_xy + Eigen::Vector2d(0, 0.25), w.spec().table.top_z()));
  EXPECT_FALSE(Success(task, w)) << "on the table beside the pot";
}

TEST_F(CoverTest, LidStillInTheGripperFails) {
  const Eigen::Vector3d p_knob =
      w.ObjectPose(lid).translation() + Eigen::Vector3d(0, 0, task.expert.grasp_height_offset);
  sim::MoveTcpTo(w, p_knob + Eigen::Vector3d(0, 0, 0.08), -0.5, 0.02, 0.002, 200);
  sim::MoveTcpTo(w, p_knob, -0.5, 0.01, 0.002, 100);
  CloseSlowly(w, 8);
  ASSERT_TRUE(w.Touching(sim::BodyRef::Object(lid), sim::BodyRef::Gripper()));
  // Teleport pot under the held lid, rim just under the lid.
  const Eigen::Vector3d p_lid = w.ObjectPose(lid).translation();
  const double lid_bottom = p_lid.z() - w.object_geometry(lid).com_height;
  w.SetObjectPose(pot, UprightAt(w, pot, p_lid.head<2>(),
                                 lid_bottom - task.objects[pot].spec.size.z() - 0.002));
  EXPECT_NEAR(CoveredFraction(w, lid, pot), 1.0, 1e-6);
  EXPECT_FALSE(Success(task, w)) << "held";
}

// An in-code task: the close_pot pot and the upright predicate.
TaskSpec UprightTask() {
  TaskSpec task = Shipped("close_pot");
  task.success = MakeSuccess("upright", UprightParams{.object = "pot", .max_tilt_deg = 15.0});
  return task;
}

TEST(UprightTest, PotOnItsSideFailsStandingSucceeds) {
  const TaskSpec task = UprightTask();
  sim::World w = DefaultWorld(task);
  const int pot = w.ObjectIndex("pot");
  EXPECT_TRUE(Success(task, w)) << "standing at rest";
  // Lying on its side: the axis 90 degrees from vertical, resting on the wall.
  const double r = task.objects[pot].spec.size.x();
  core::Pose X = w.ObjectPose(pot);
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation().z() = w.spec().table.top_z() + r;
  w.SetObjectPose(pot, X);
  w.StepPhysics(250);
  EXPECT_LT(w.ObjectPose(pot).linear()(2, 2),
            std::cos(task.success.Params<UprightParams>().max_tilt_deg * M_PI / 180));
  EXPECT_FALSE(Success(task, w));
  // Tilted just past the limit.
  X = w.ObjectPose(pot);
  X.linear() =
      Eigen::AngleAxisd((task.success.Params<UprightParams>().max_tilt_deg + 2) * M_PI / 180,
                        Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  w.SetObjectPose(pot, X);
  EXPECT_FALSE(Success(task, w));
}

TEST(UprightTest, PotUprightButInTheGripperFails) {
  const TaskSpec task = UprightTask();
  sim::World w = DefaultWorld(task);
  const int pot = w.ObjectIndex("pot");
  const sim::ObjectSpec& spec = task.objects[pot].spec;
  // Fingers (closing along world y) straddle the wall on the pot's +y side, 2 cm down the rim.
  const Eigen::Vector3d p_pot = w.ObjectPose(pot).translation();
  const Eigen::Vector3d p_grasp(p_pot.x(), p_pot.y() + spec.size.x() - spec.size.y() / 2,
                                w.spec().table.top_z() + spec.size.z() - 0.005);
  sim::MoveTcpTo(w, p_grasp + Eigen::Vector3d(0, 0, 0.08), -0.6, 0.02, 0.002, 200);
  sim::MoveTcpTo(w, p_grasp, -0.6, 0.01, 0.002, 100);
  CloseSlowly(w, 8);
  ASSERT_TRUE(w.Touching(sim::BodyRef::Object(pot), sim::BodyRef::Gripper()));
  EXPECT_GT(w.ObjectPose(pot).linear()(2, 2),
            std::cos(task.success.Params<UprightParams>().max_tilt_deg * M_PI / 180));
  EXPECT_FALSE(Success(task, w)) << "upright but held";
  sim::HoldFor(w, 6, -1.0);
  sim::MoveTcpTo(w, p_grasp + Eigen::Vector3d(0, 0, 0.08), -1.0, 0.02, 0.002, 100);
  sim::HoldFor(w, 5, -1.0);
  EXPECT_TRUE(Success(task, w)) << "released";
}

class InsideTest : public ::testing::Test {
 protected:
  TaskSpec task = Shipped("put_both");
  sim::World w = DefaultWorld(task);
  int cheese = w.ObjectIndex("cream_cheese"), butter = w.ObjectIndex("butter");
  int basket = w.ObjectIndex("basket");
  Eigen::Vector2d basket_xy = w.ObjectPose(basket).translation().head<2>();
  double floor = w.spec().table.top_z() + sim::kBasketWall;
  const sim::ObjectSpec& basket_spec = task.objects[basket].spec;
  // Box yawed 90 degrees (its long side across the basket), resting at `xy` with bottom `z`.
  core::Pose Box(int i, const Eigen::Vector2d& xy, double z) const {
    core::Pose X = UprightAt(w, i, xy, z);
    X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return X;
  }
};

TEST_F(InsideTest, BothBoxesInTheBasketSucceedOneIsNotEnough) {
  EXPECT_FALSE(Success(task, w)) << "at their start";
  w.SetObjectPose(cheese, Box(cheese, basket_xy + Eigen::Vector2d(-0.07, 0), floor));
  EXPECT_TRUE(Success(task.success.Params<AllParams>().all[0], w));
  EXPECT_FALSE(Success(task, w)) << "only the cream cheese inside";
  w.SetObjectPose(butter, Box(butter, basket_xy + Eigen::Vector2d(0.07, 0), floor));
  EXPECT_TRUE(Success(task.success.Params<AllParams>().all[1], w));
  EXPECT_TRUE(Success(task, w));
}

TEST_F(InsideTest, BoxOnTheRimFails) {
  w.SetObjectPose(butter, Box(butter, basket_xy + Eigen::Vector2d(0.07, 0), floor));
  // Lying across the basket's +x wall, on the rim.
  const double rim = w.spec().table.top_z() + basket_spec.size.z();
  w.SetObjectPose(
      cheese,
      Box(cheese, basket_xy + Eigen::Vector2d(basket_spec.size.x() / 2 - sim::kBasketWall / 2, 0),
          rim));
  EXPECT_FALSE(Success(task.success.Params<AllParams>().all[0], w));
  EXPECT_FALSE(Success(task, w));
  w.StepPhysics(500);  // wherever it falls, off the rim it is inside or outside, not on it
  const bool inside = Success(task.success.Params<AllParams>().all[0], w);
  const Eigen::Vector3d p = w.ObjectPose(basket).inverse() * w.ObjectPose(cheese).translation();
  EXPECT_EQ(inside, std::abs(p.x()) < basket_spec.size.x() / 2 - sim::kBasketWall &&
                        p.z() < basket_spec.size.z() - w.object_geometry(basket).com_height);
}

TEST_F(InsideTest, BoxBesideTheBasketOrFallingInFails) {
  w.SetObjectPose(cheese, Box(cheese, basket_xy + Eigen::Vector2d(0, 0.2), w.spec().table.top_z()));
  EXPECT_FALSE(Success(task.success.Params<AllParams>().all[0], w)) << "beside";
  w.SetObjectPose(cheese, Box(cheese, basket_xy, floor + 0.03));
  w.StepPhysics(30);  // 60 ms of free fall, still above the floor
  EXPECT_GT(w.ObjectLinearVelocity(cheese).norm(),
            task.success.Params<AllParams>().all[0].Params<InsideParams>().max_speed);
  EXPECT_FALSE(Success(task.success.Params<AllParams>().all[0], w)) << "falling";
}

class KnobTest : public ::testing::Test {
 protected:
  TaskSpec task = Shipped("turn_on_stove");
  sim::World w = DefaultWorld(task);
  const std::string& joint = task.success.Params<JointParams>().joint;
};

TEST_F(KnobTest, TurnedAndLeftSucceedsTurnedBackFails) {
  EXPECT_FALSE(Success(task, w)) << "off";
  const double on = task.success.Params<JointParams>().min_position + 0.2;
  w.SetArticulatedJointPosition(0, joint, on);
  EXPECT_TRUE(Success(task, w));
  // Joint friction keeps it there for a second without the gripper.
  w.StepPhysics(500);
  EXPECT_NEAR(w.ArticulatedJointPosition(0, joint), on, kJointHoldTolerance);
  EXPECT_TRUE(Success(task, w));
  // Turned back below the threshold.
  w.SetArticulatedJointPosition(0, joint, task.success.Params<JointParams>().min_position - 0.2);
  EXPECT_FALSE(Success(task, w));
  SuccessTracker tracker(task);
  for (int k = 0; k < task.success.hold_steps; ++k) EXPECT_FALSE(tracker.Update(w));
}

TEST_F(KnobTest, TurnedButStillHeldFails) {
  // The expert up to the moment it begins to release: knob turned, fingers still on it.
  Expert expert(task, 0);
  sim::Action a = expert.Act(w);
  while (!expert.done() && expert.phase() != Expert::Phase::kRelease) {
    w.Step(a);
    a = expert.Act(w);
  }
  ASSERT_EQ(expert.phase(), Expert::Phase::kRelease);
  ASSERT_GE(w.ArticulatedJointPosition(0, joint), task.success.Params<JointParams>().min_position);
  ASSERT_TRUE(w.Touching(sim::BodyRef::Articulated(0), sim::BodyRef::Gripper()));
  EXPECT_FALSE(Success(task, w));
  w.Step(a);
  while (!expert.done()) w.Step(expert.Act(w));
  EXPECT_TRUE(Success(task, w)) << "released and retreated";
}

TEST(StoveMokaTest, BothMustHoldAtOnce) {
  const TaskSpec task = Shipped("stove_moka");
  sim::World w = DefaultWorld(task);
  const int moka = w.ObjectIndex("moka");
  const SuccessSpec& knob = task.success.Params<AllParams>().all[0];
  const SuccessSpec& on_burner = task.success.Params<AllParams>().all[1];
  const Eigen::Vector3d p_burner =
      w.ArticulatedLinkPose(0, on_burner.Params<PlaceParams>().target_link).translation();
  const core::Pose X_start = w.ObjectPose(moka);
  EXPECT_FALSE(Success(task, w)) << "start";
  // Stove on, moka pot beside the burner (on the table, just outside the stove).
  w.SetArticulatedJointPosition(0, knob.Params<JointParams>().joint,
                                knob.Params<JointParams>().min_position + 0.2);
  EXPECT_TRUE(Success(knob, w));
  EXPECT_FALSE(Success(task, w)) << "moka pot at its start";
  w.SetObjectPose(moka, UprightAt(w, moka, p_burner.head<2>() + Eigen::Vector2d(0, 0.2),
                                  w.spec().table.top_z()));
  EXPECT_FALSE(Success(on_burner, w));
  EXPECT_FALSE(Success(task, w)) << "stove on, moka pot beside the burner";
  // On the burner's rim: the centre outside the burner disc shrunk by the margin.
  w.SetObjectPose(
      moka, UprightAt(w, moka,
                      p_burner.head<2>() +
                          Eigen::Vector2d(0, on_burner.Params<PlaceParams>().target_radius - 0.01),
                      p_burner.z()));
  EXPECT_FALSE(Success(task, w)) << "moka pot half off the burner";
  // On the burner, stove on: success; stove off again: failure.
  w.SetObjectPose(moka, UprightAt(w, moka, p_burner.head<2>(), p_burner.z()));
  EXPECT_TRUE(Success(task, w));
  w.SetArticulatedJointPosition(0, knob.Params<JointParams>().joint,
                                knob.Params<JointParams>().min_position - 0.2);
  EXPECT_FALSE(Success(task, w)) << "moka pot on the burner, stove off";
  w.SetObjectPose(moka, X_start);
}

}  // namespace
}  // namespace axisbench::task

namespace axisbench::task {
namespace {

// A zero-action policy (no motion, gripper command 0) over a 4 x 4 grid of the first object's
// (or the articulated object's) spawn area, others at their defaults, scores 0 on every new task.
class ZeroActionTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ZeroActionTest, ScoresZeroOverAGrid) {
  constexpr int kGrid = 4;
  const TaskSpec task = Shipped(GetParam());
  const bool object = !task.objects.empty();
  const Spawn& spawn = object ? task.objects[0].spawn : task.articulated[0].spawn;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  for (const auto& r : spawn.regions) {
    lo = lo.cwiseMin(r.center - r.extent / 2);
    hi = hi.cwiseMax(r.center + r.extent / 2);
  }
  int successes = 0;
  for (int ix = 0; ix < kGrid; ++ix) {
    for (int iy = 0; iy < kGrid; ++iy) {
      InitialPlacement p = DefaultPlacement(task);
      Placement& moved = object ? p.objects[0] : p.articulated[0];
      moved.xy = lo + (hi - lo).cwiseProduct(Eigen::Vector2d(ix, iy) / (kGrid - 1));
      sim::World w(MakeWorldSpec(task), SimPlacement(task, p));
      SuccessTracker tracker(task);
      for (int t = 0; t < task.max_steps && !tracker.success(); ++t) {
        w.Step(sim::Action::Zero());
        tracker.Update(w);
      }
      successes += tracker.success();
    }
  }
  EXPECT_EQ(successes, 0);
}

INSTANTIATE_TEST_SUITE_P(NewTasks, ZeroActionTest, ::testing::ValuesIn(testing::NewTaskNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace axisbench::task
