#include "axisbench/sim/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/sim/world.hpp"
#include "common/matchers.hpp"

namespace axisbench::sim {
namespace {

constexpr double kFkPositionTol = 1e-4;            // m (0.1 mm)
constexpr double kFkRotationTol = 0.01 * M_PI / 180;  // rad (0.01 deg)
constexpr double kIkPositionTol = 1e-3;            // m
constexpr double kIkRotationTol = 0.5 * M_PI / 180;   // rad
constexpr int kSamples = 1000;

// Textbook DH forward kinematics of the UR5e (UR's published parameters), independent of the
// URDF: T = prod Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), then the tool offset of the flange.
core::Pose DhForward(const Eigen::VectorXd& q) {
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]);
    const double ca = std::cos(alpha[i]), sa = std::sin(alpha[i]);
    Eigen::Matrix4d A;
    A << ct, -st * ca, st * sa, a[i] * ct,  //
        st, ct * ca, -ct * sa, a[i] * st,   //
        0, sa, ca, d[i],                    //
        0, 0, 0, 1;
    T = T * A;
  }
  core::Pose X;
  X.matrix() = T;
  return X;
}

// The gripper's tcp sits 0.125 m along the flange z axis.
core::Pose FlangeToTcp() {
  core::Pose X = core::Pose::Identity();
  X.translation().z() = 0.125;
  return X;
}

Eigen::VectorXd RandomQ(core::Rng& rng, const ArmKinematics& arm) {
  Eigen::VectorXd q(arm.dof());
  for (int k = 0; k < arm.dof(); ++k) q[k] = rng.Uniform(arm.lower()[k], arm.upper()[k]);
  return q;
}

class KinematicsTest : public ::testing::Test {
 protected:
  KinematicsTest()
      : model_(LoadUrdf(core::ResolveResource("robots/ur5e_rg2.urdf"))),
        flange_(model_, "flange"),
        tcp_(model_, "tcp") {}
  RobotModel model_;
  ArmKinematics flange_, tcp_;
};

TEST_F(KinematicsTest, EigenFkMatchesDh) {
  core::Rng rng(11);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::VectorXd q = RandomQ(rng, flange_);
    const core::Pose X_dh = DhForward(q);
    const core::Pose X = flange_.Fk(q);
    ASSERT_LT((X.translation() - X_dh.translation()).norm(), kFkPositionTol);
    ASSERT_LT(core::RotationDistance(X.linear(), X_dh.linear()), kFkRotationTol);
  }
}

TEST_F(KinematicsTest, BulletMultibodyFkMatchesDh) {
  WorldSpec spec;
  World world(spec);
  core::Rng rng(12);
  double worst_pos = 0, worst_rot = 0;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::VectorXd q = RandomQ(rng, flange_);
    world.SetArmPositions(q);
    const core::Pose X_dh = DhForward(q);
    const core::Pose X_flange = world.LinkPose("flange");
    const core::Pose X_tcp = world.TcpPose();
    worst_pos = std::max(worst_pos, (X_flange.translation() - X_dh.translation()).norm());
    worst_rot = std::max(worst_rot, core::RotationDistance(X_flange.linear(), X_dh.linear()));
    worst_pos = std::max(worst_pos, (X_tcp.translation() - (X_dh * FlangeToTcp()).translation()).norm());
  }
  EXPECT_LT(worst_pos, kFkPositionTol);
  EXPECT_LT(worst_rot, kFkRotationTol);
}

TEST_F(KinematicsTest, JacobianMatchesFiniteDifferences) {
  constexpr double kStep = 1e-6;       // rad
  constexpr double kJacobianTol = 1e-5;  // m/rad
  core::Rng rng(13);
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = RandomQ(rng, tcp_);
    const Eigen::MatrixXd J = tcp_.Jacobian(q);
    for (int k = 0; k < tcp_.dof(); ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += kStep;
      qm[k] -= kStep;
      const auto e = core::PoseError(tcp_.Fk(qp), tcp_.Fk(qm)) / (2 * kStep);
      EXPECT_TRUE(testing::EigenNear(J.col(k), e, kJacobianTol)) << "column " << k;
    }
  }
}

TEST_F(KinematicsTest, IkSolvesRandomTablePoses) {
  // Targets: random joint configurations whose TCP lies over the table workspace
  // (x 0.25..0.75 m, |y| < 0.35 m, z 0.02..0.45 m) with the gripper pointing down within 60 deg;
  // each is solved from the home configuration.
  WorldSpec spec;
  const Eigen::VectorXd home = Eigen::Map<const Eigen::VectorXd>(spec.control.home_q.data(), 6);
  core::Rng rng(14);
  int solved = 0, tried = 0;
  double worst_pos = 0, worst_rot = 0;
  while (tried < kSamples) {
    const Eigen::VectorXd q = RandomQ(rng, tcp_);
    const core::Pose X = tcp_.Fk(q);
    const Eigen::Vector3d p = X.translation();
    const double down = -X.linear().col(2).z();
    if (p.x() < 0.25 || p.x() > 0.75 || std::abs(p.y()) > 0.35 || p.z() < 0.02 || p.z() > 0.45 ||
        down < std::cos(M_PI / 3)) {
      continue;
    }
    ++tried;
    const IkResult r = tcp_.SolveIk(X, home);
    const core::Pose X_sol = tcp_.Fk(r.q);
    const double pos = (X_sol.translation() - p).norm();
    const double rot = core::RotationDistance(X_sol.linear(), X.linear());
    worst_pos = std::max(worst_pos, pos);
    worst_rot = std::max(worst_rot, rot);
    solved += r.converged && pos < kIkPositionTol && rot < kIkRotationTol;
    ASSERT_TRUE(((r.q.array() >= tcp_.lower().array()) && (r.q.array() <= tcp_.upper().array())).all());
  }
  EXPECT_EQ(solved, kSamples) << "worst position error " << worst_pos << " m, rotation "
                              << worst_rot << " rad";
}

}  // namespace
}  // namespace axisbench::sim
