#pragma once
// Conversions between Eigen and Bullet types (private to the sim layer).

#include <LinearMath/btTransform.h>

#include <Eigen/Geometry>

#include "axisbench/core/se3.hpp"

namespace axisbench::sim {

inline btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d FromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btQuaternion ToBtQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

inline btTransform ToBt(const core::Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                 R(2, 1), R(2, 2)),
                     ToBt(X.translation()));
}

inline core::Pose FromBt(const btTransform& X) {
  core::Pose out = core::Pose::Identity();
  const btMatrix3x3& B = X.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = B[r][c];
  }
  out.translation() = FromBt(X.getOrigin());
  return out;
}

}  // namespace axisbench::sim
