#include "axisbench/sim/kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"

namespace axisbench::sim {

ArmKinematics::ArmKinematics(const RobotModel& model, const std::string& tip_link) {
  std::vector<int> chain;  // joint indices, tip to root
  for (int link = model.LinkIndex(tip_link); model.links[link].parent_joint >= 0;) {
    const int j = model.links[link].parent_joint;
    chain.push_back(j);
    link = model.joints[j].parent_link;
  }
  std::reverse(chain.begin(), chain.end());
  for (int j : chain) {
    const Joint& joint = model.joints[j];
    Step s;
    s.X_PJ = joint.X_PJ;
    s.axis = joint.axis;
    s.prismatic = joint.type == JointType::kPrismatic;
    s.movable = joint.movable();
    if (s.movable && joint.mimic) {
      throw InputError(model.source.string() + ": chain to '" + tip_link +
                       "' passes a mimic joint '" + joint.name + "'");
    }
    steps_.push_back(s);
    if (s.movable) joints_.push_back(j);
  }
  lower_.resize(dof());
  upper_.resize(dof());
  for (int i = 0; i < dof(); ++i) {
    lower_[i] = model.joints[joints_[i]].lower;
    upper_[i] = model.joints[joints_[i]].upper;
  }
}

core::Pose ArmKinematics::Fk(const Eigen::VectorXd& q) const {
  AXB_CHECK(q.size() == dof(), "Fk: wrong number of joint positions");
  core::Pose X = core::Pose::Identity();
  int k = 0;
  for (const Step& s : steps_) {
    X = X * s.X_PJ;
    if (!s.movable) continue;
    if (s.prismatic) {
      X.translation() += X.linear() * (s.axis * q[k]);
    } else {
      X.linear() = X.linear() * Eigen::AngleAxisd(q[k], s.axis).toRotationMatrix();
    }
    ++k;
  }
  return X;
}

Eigen::MatrixXd ArmKinematics::Jacobian(const Eigen::VectorXd& q) const {
  AXB_CHECK(q.size() == dof(), "Jacobian: wrong number of joint positions");
  std::vector<Eigen::Vector3d> axes, origins;
  core::Pose X = core::Pose::Identity();
  int k = 0;
  for (const Step& s : steps_) {
    X = X * s.X_PJ;
    if (!s.movable) continue;
    axes.push_back(X.linear() * s.axis);
    origins.push_back(X.translation());
    if (s.prismatic) {
      X.translation() += X.linear() * (s.axis * q[k]);
    } else {
      X.linear() = X.linear() * Eigen::AngleAxisd(q[k], s.axis).toRotationMatrix();
    }
    ++k;
  }
  Eigen::MatrixXd J(6, dof());
  k = 0;
  for (const Step& s : steps_) {
    if (!s.movable) continue;
    if (s.prismatic) {
      J.col(k) << axes[k], Eigen::Vector3d::Zero();
    } else {
      J.col(k) << axes[k].cross(X.translation() - origins[k]), axes[k];
    }
    ++k;
  }
  return J;
}

IkResult ArmKinematics::Solve(const core::Pose& X_target, Eigen::VectorXd q,
                              const IkOptions& options) const {
  IkResult r;
  const double lambda2 = options.damping * options.damping;
  for (r.iterations = 0; r.iterations <= options.max_iterations; ++r.iterations) {
    const auto e = core::PoseError(X_target, Fk(q));
    r.position_error = e.head<3>().norm();
    r.rotation_error = e.tail<3>().norm();
    if (r.position_error < options.position_tolerance &&
        r.rotation_error < options.rotation_tolerance) {
      r.converged = true;
      break;
    }
    if (r.iterations == options.max_iterations) break;
    const Eigen::MatrixXd J = Jacobian(q);
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() + lambda2 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step) dq *= options.max_step / largest;
    q = (q + dq).cwiseMax(lower_).cwiseMin(upper_);
  }
  r.q = q;
  return r;
}

IkResult ArmKinematics::SolveIk(const core::Pose& X_target, const Eigen::VectorXd& q_seed,
                                const IkOptions& options) const {
  AXB_CHECK(q_seed.size() == dof(), "SolveIk: wrong seed size");
  IkResult best = Solve(X_target, q_seed.cwiseMax(lower_).cwiseMin(upper_), options);
  core::Rng rng(options.restart_seed);
  for (int i = 0; i < options.restarts && !best.converged; ++i) {
    Eigen::VectorXd q(dof());
    for (int k = 0; k < dof(); ++k) {
      // Continuous joints have infinite limits: sample one turn around the seed.
      const double lo = std::isfinite(lower_[k]) ? lower_[k] : q_seed[k] - M_PI;
      const double hi = std::isfinite(upper_[k]) ? upper_[k] : q_seed[k] + M_PI;
      q[k] = rng.Uniform(lo, hi);
    }
    IkResult r = Solve(X_target, q, options);
    if (r.converged || r.position_error + r.rotation_error <
                           best.position_error + best.rotation_error) {
      best = r;
    }
  }
  return best;
}

}  // namespace axisbench::sim
