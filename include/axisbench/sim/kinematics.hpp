#pragma once
// Forward and inverse kinematics of a serial chain of a RobotModel, in plain Eigen (no physics
// engine): the controller's model of the arm.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/se3.hpp"
#include "axisbench/sim/urdf.hpp"

namespace axisbench::sim {

struct IkOptions {
  int max_iterations = 100;
  double position_tolerance = 1e-5;  // m
  double rotation_tolerance = 1e-4;  // rad
  double damping = 1e-3;             // Levenberg–Marquardt damping (m or rad)
  double max_step = 0.5;             // largest joint change per iteration (rad or m)
  int restarts = 20;                 // random restarts when the seed does not converge
  uint64_t restart_seed = 1;         // restarts are seeded, so IK is deterministic
};

struct IkResult {
  Eigen::VectorXd q;
  bool converged = false;
  double position_error = 0.0;  // m
  double rotation_error = 0.0;  // rad
  int iterations = 0;
};

// The chain of movable joints from the model's root link to `tip_link`.
class ArmKinematics {
 public:
  ArmKinematics(const RobotModel& model, const std::string& tip_link);

  int dof() const { return static_cast<int>(joints_.size()); }
  const std::vector<int>& joint_indices() const { return joints_; }  // into model.joints
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  // Pose of the tip link in the root frame for joint positions q (dof()).
  core::Pose Fk(const Eigen::VectorXd& q) const;

  // Geometric Jacobian (6 x dof) of the tip in the root frame: rows [v; omega].
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& q) const;

  // Joint positions within limits putting the tip at X_target, starting from q_seed.
  // Damped least squares; if the seed does not converge, seeded random restarts.
  IkResult SolveIk(const core::Pose& X_target, const Eigen::VectorXd& q_seed,
                   const IkOptions& options = {}) const;

 private:
  IkResult Solve(const core::Pose& X_target, Eigen::VectorXd q, const IkOptions& options) const;

  struct Step {  // one joint of the chain: fixed offset, then motion about/along the axis
    core::Pose X_PJ;
    Eigen::Vector3d axis;
    bool prismatic = false;
    bool movable = false;
  };
  std::vector<Step> steps_;  // from the root to the tip, fixed joints included
  std::vector<int> joints_;
  Eigen::VectorXd lower_, upper_;
};

}  // namespace axisbench::sim
