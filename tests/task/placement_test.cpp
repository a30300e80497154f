#include "axisbench/task/placement.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "axisbench/core/error.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using testing::Shipped;

constexpr double kPoseTolerance = 1e-9;  // m or rad, placement vs the built world
constexpr int kDraws = 2000;

bool InRegion(const SpawnRegion& r, const Placement& p) {
  const Eigen::Vector2d d = (p.xy - r.center).cwiseAbs();
  const double yaw_deg = p.yaw * 180.0 / M_PI;
  return d.x() <= 0.5 * r.extent.x() && d.y() <= 0.5 * r.extent.y() && yaw_deg >= r.yaw_deg[0] &&
         yaw_deg <= r.yaw_deg[1];
}

TEST(PlacementTest, DrawsLieInTheirRegionsAndUseEveryRegion) {
  const TaskSpec task = Shipped("pick_up_bowl");
  const auto& regions = task.objects[0].spawn.regions;
  std::vector<int> counts(regions.size(), 0);
  core::Rng rng(7);
  for (int i = 0; i < kDraws; ++i) {
    const InitialPlacement p = SampleInitialPlacement(task, rng);
    ASSERT_EQ(p.objects.size(), 1u);
    const Placement& b = p.objects[0];
    ASSERT_GE(b.region, 0);
    EXPECT_TRUE(InRegion(regions[b.region], b)) << b.xy.transpose();
    ++counts[b.region];
  }
  // Uniform over 8 regions: each expects kDraws / 8 = 250; 5 sigma is about 75.
  constexpr int kMinPerRegion = 170;
  for (size_t r = 0; r < counts.size(); ++r) EXPECT_GT(counts[r], kMinPerRegion) << regions[r].name;
}

TEST(PlacementTest, PickUpBowlLeavesTheTableCentreEmpty) {
  // The novel-position setup: no training region covers the middle of the workspace.
  const TaskSpec task = Shipped("pick_up_bowl");
  const Eigen::Vector2d centre(0.5, 0.0);
  constexpr double kEmptyRadius = 0.10;  // m
  core::Rng rng(3);
  for (int i = 0; i < kDraws; ++i) {
    EXPECT_GT((SampleInitialPlacement(task, rng).objects[0].xy - centre).norm(), kEmptyRadius);
  }
}

TEST(PlacementTest, SameSeedSamePlacement) {
  const TaskSpec task = Shipped("pick_place_bowl");
  for (uint64_t seed : {0u, 1u, 99u}) {
    core::Rng a(seed), b(seed);
    const InitialPlacement pa = SampleInitialPlacement(task, a);
    const InitialPlacement pb = SampleInitialPlacement(task, b);
    for (size_t i = 0; i < pa.objects.size(); ++i) {
      EXPECT_EQ(pa.objects[i].xy, pb.objects[i].xy);
      EXPECT_EQ(pa.objects[i].yaw, pb.objects[i].yaw);
      EXPECT_EQ(pa.objects[i].region, pb.objects[i].region);
    }
  }
}

TEST(PlacementTest, FootprintsKeepTheClearance) {
  const TaskSpec task = Shipped("pick_place_bowl");
  const double min_gap = FootprintRadius(task.objects[0].spec) +
                         FootprintRadius(task.objects[1].spec) + task.spawn_clearance;
  core::Rng rng(11);
  for (int i = 0; i < kDraws; ++i) {
    const InitialPlacement p = SampleInitialPlacement(task, rng);
    EXPECT_GE((p.objects[0].xy - p.objects[1].xy).norm(), min_gap);
  }
}

TEST(PlacementTest, ImpossibleClearanceIsAnInputError) {
  TaskSpec task = Shipped("pick_place_bowl");
  task.spawn_clearance = 2.0;  // m: wider than the table
  core::Rng rng(0);
  EXPECT_THROW(SampleInitialPlacement(task, rng), InputError);
}

TEST(PlacementTest, DefaultPlacementUsesDefaultsThenRegionCentres) {
  TaskSpec task = Shipped("pick_place_bowl");
  InitialPlacement p = DefaultPlacement(task);
  EXPECT_EQ(p.objects[0].xy, *task.objects[0].spawn.default_xy);
  EXPECT_EQ(p.objects[0].region, -1);
  task.objects[1].spawn.default_xy.reset();
  p = DefaultPlacement(task);
  EXPECT_EQ(p.objects[1].xy, task.objects[1].spawn.regions[0].center);
  EXPECT_EQ(p.objects[1].region, 0);
}

TEST(PlacementTest, WorldSpecPutsThingsWherePlaced) {
  const TaskSpec task = Shipped("pick_place_bowl");
  core::Rng rng(5);
  const InitialPlacement p = SampleInitialPlacement(task, rng);
  const sim::WorldSpec spec = MakeWorldSpec(task);
  EXPECT_DOUBLE_EQ(spec.physics.control_hz, task.physics.control_hz);
  sim::World world(spec, SimPlacement(task, p));
  for (int i = 0; i < world.num_objects(); ++i) {
    const core::Pose X = world.ObjectPose(i);
    EXPECT_NEAR((X.translation().head<2>() - p.objects[i].xy).norm(), 0.0, kPoseTolerance);
    const Eigen::Vector3d x_axis = X.linear().col(0);
    EXPECT_NEAR(std::remainder(std::atan2(x_axis.y(), x_axis.x()) - p.objects[i].yaw, 2 * M_PI),
                0.0, kPoseTolerance);
  }
}

TEST(PlacementTest, ArticulatedObjectsArePlacedToo) {
  const TaskSpec task = Shipped("open_drawer");
  core::Rng rng(2);
  const InitialPlacement p = SampleInitialPlacement(task, rng);
  ASSERT_EQ(p.articulated.size(), 1u);
  sim::World world(MakeWorldSpec(task), SimPlacement(task, p));
  const int cabinet = world.ArticulatedIndex("cabinet");
  const core::Pose X_WB = world.ArticulatedLinkPose(cabinet, "body");
  EXPECT_NEAR((X_WB.translation().head<2>() - p.articulated[0].xy).norm(), 0.0, kPoseTolerance);
  EXPECT_NEAR(world.ArticulatedJointPosition(cabinet, "drawer_joint"), 0.0, kPoseTolerance);
}

TEST(PlacementTest, MismatchedPlacementIsAnInputError) {
  const TaskSpec task = Shipped("pick_place_bowl");
  InitialPlacement p = DefaultPlacement(task);
  p.objects.pop_back();
  EXPECT_THROW(SimPlacement(task, p), InputError);
}

}  // namespace
}  // namespace axisbench::task
