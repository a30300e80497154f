#include "axisbench/task/success.hpp"

#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::task {
namespace {

bool OverFootprint(const sim::ObjectSpec& target, const core::Pose& X_WT,
                   const Eigen::Vector3d& p_W, double margin) {
  // The point in the target's frame; its footprint is about the body-frame z axis.
  const Eigen::Vector3d p_T = X_WT.inverse() * p_W;
  if (target.shape == sim::ObjectShape::kBox) {
    const Eigen::Vector2d half = 0.5 * target.size.head<2>() - Eigen::Vector2d::Constant(margin);
    return std::abs(p_T.x()) <= half.x() && std::abs(p_T.y()) <= half.y();
  }
  return p_T.head<2>().norm() <= FootprintRadius(target) - margin;
}

}  // namespace

bool Success(const TaskSpec& task, const sim::World& world) {
  const SuccessSpec& s = task.success;
  switch (s.type) {
    case SuccessSpec::Type::kContact: {
      const int i = world.ObjectIndex(s.object);
      return world.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
    }
    case SuccessSpec::Type::kLift: {
      const int i = world.ObjectIndex(s.object);
      const double rest_z = world.spec().table.top_z() + world.object_geometry(i).com_height;
      if (world.ObjectPose(i).translation().z() - rest_z < s.height) return false;
      return !s.require_contact ||
             world.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
    }
    case SuccessSpec::Type::kPlace: {
      const int i = world.ObjectIndex(s.object);
      const int t = world.ObjectIndex(s.target);
      if (!OverFootprint(world.spec().objects[t], world.ObjectPose(t),
                         world.ObjectPose(i).translation(), s.footprint_margin)) {
        return false;
      }
      if (world.ObjectLinearVelocity(i).norm() >= s.max_speed) return false;
      return !world.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
    }
    case SuccessSpec::Type::kJoint: {
      const int a = world.ArticulatedIndex(s.articulated);
      return world.ArticulatedJointPosition(a, s.joint) >= s.min_position;
    }
  }
  throw InternalError("Success: unknown predicate type");
}

SuccessTracker::SuccessTracker(const TaskSpec& task) : task_(&task) {}

bool SuccessTracker::Update(const sim::World& world) {
  if (!success()) {
    consecutive_ = Success(*task_, world) ? consecutive_ + 1 : 0;
    if (consecutive_ >= task_->success.hold_steps) success_step_ = steps_;
  }
  ++steps_;
  return success();
}

}  // namespace axisbench::task
