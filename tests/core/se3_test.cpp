#include "axisbench/core/se3.hpp"

#include <gtest/gtest.h>

#include "axisbench/core/rng.hpp"
#include "common/matchers.hpp"

namespace axisbench::core {
namespace {

constexpr double kTol = 1e-9;  // pure arithmetic, rad or m

TEST(Se3Test, AxisAngleRoundTrip) {
  Rng rng(5);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d w = rng.UnitVector() * rng.Uniform(0.0, M_PI - 1e-6);
    const Eigen::Matrix3d R = RotationFromAxisAngle(w);
    EXPECT_TRUE(testing::EigenNear(AxisAngleFromRotation(R), w, kTol));
    EXPECT_NEAR(RotationDistance(Eigen::Matrix3d::Identity(), R), w.norm(), kTol);
  }
}

TEST(Se3Test, RpyMatchesUrdfConvention) {
  // Yaw of 90 degrees maps +x to +y; roll of 90 degrees maps +y to +z.
  const Pose yaw = PoseFromXyzRpy({0, 0, 0}, {0, 0, M_PI / 2});
  EXPECT_TRUE(testing::EigenNear(yaw.linear() * Eigen::Vector3d::UnitX(),
                                 Eigen::Vector3d::UnitY(), kTol));
  const Pose roll = PoseFromXyzRpy({1, 2, 3}, {M_PI / 2, 0, 0});
  EXPECT_TRUE(testing::EigenNear(roll.linear() * Eigen::Vector3d::UnitY(),
                                 Eigen::Vector3d::UnitZ(), kTol));
  EXPECT_TRUE(testing::EigenNear(roll.translation(), Eigen::Vector3d(1, 2, 3), kTol));
}

TEST(Se3Test, PoseErrorIsZeroAtTargetAndPointsToIt) {
  const Pose a = PoseFromXyzRpy({0.1, 0.2, 0.3}, {0.1, -0.2, 0.3});
  EXPECT_LT(PoseError(a, a).norm(), kTol);
  Pose b = a;
  b.translation() += Eigen::Vector3d(0.01, 0, 0);
  b.linear() = RotationFromAxisAngle({0, 0, 0.05}) * a.linear();
  const auto e = PoseError(b, a);
  EXPECT_TRUE(testing::EigenNear(e.head<3>(), Eigen::Vector3d(0.01, 0, 0), kTol));
  EXPECT_TRUE(testing::EigenNear(e.tail<3>(), Eigen::Vector3d(0, 0, 0.05), kTol));
}

}  // namespace
}  // namespace axisbench::core
