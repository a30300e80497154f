#pragma once
// SE(3) helpers on Eigen. Rotations as axis-angle vectors (direction = axis, norm = angle in
// radians), the representation of the action space and of observation/state.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace axisbench::core {

using Pose = Eigen::Isometry3d;

// Rotation matrix of an axis-angle vector (exponential map).
Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& axis_angle);

// Axis-angle vector of a rotation matrix (logarithm), angle in [0, pi].
Eigen::Vector3d AxisAngleFromRotation(const Eigen::Matrix3d& R);

// Angle in radians of the rotation taking `a` to `b`.
double RotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Pose from translation and roll-pitch-yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
Pose PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

// 6-vector error [translation; rotation] taking `current` to `target`, both in the same frame:
// translation target - current, rotation log(R_target R_current^T) (about that frame's axes).
Eigen::Matrix<double, 6, 1> PoseError(const Pose& target, const Pose& current);

}  // namespace axisbench::core
