#include "axisbench/task/success.hpp"

#include <algorithm>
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

double DiscOverlapArea(double r1, double r2, double d) {
  if (r1 <= 0 || r2 <= 0) return 0.0;
  if (d >= r1 + r2) return 0.0;
  if (d <= std::abs(r1 - r2)) return M_PI * std::pow(std::min(r1, r2), 2);
  // Two circular segments cut by the common chord.
  const double a1 = std::acos(std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0));
  return r1 * r1 * (a1 - std::sin(2 * a1) / 2) + r2 * r2 * (a2 - std::sin(2 * a2) / 2);
}

double CoveredFraction(const sim::World& world, int object, int target) {
  const sim::ObjectSpec& t = world.spec().objects[target];
  ContainerInterior interior;
  const double opening = Interior(t, &interior) ? interior.radius : FootprintRadius(t);
  const double lid = FootprintRadius(world.spec().objects[object]);
  const double d = (world.ObjectPose(object).translation().head<2>() -
                    world.ObjectPose(target).translation().head<2>())
                       .norm();
  return DiscOverlapArea(lid, opening, d) / (M_PI * opening * opening);
}

bool Success(const SuccessSpec& s, const sim::World& world) {
  auto released = [&](int i) {
    return !world.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
  };
  auto at_rest = [&](int i) { return world.ObjectLinearVelocity(i).norm() < s.max_speed; };
  auto tilt_ok = [&](int i) {
    return world.ObjectPose(i).linear()(2, 2) >= std::cos(s.max_tilt_deg * M_PI / 180.0);
  };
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
      if (!s.target_link.empty()) {  // a disc about a link of an articulated object
        const core::Pose X_WL =
            world.ArticulatedLinkPose(world.ArticulatedIndex(s.target), s.target_link);
        const Eigen::Vector2d d =
            world.ObjectPose(i).translation().head<2>() - X_WL.translation().head<2>();
        return d.norm() <= s.target_radius - s.footprint_margin && at_rest(i) && released(i);
      }
      const int t = world.ObjectIndex(s.target);
      if (!OverFootprint(world.spec().objects[t], world.ObjectPose(t),
                         world.ObjectPose(i).translation(), s.footprint_margin)) {
        return false;
      }
      return at_rest(i) && released(i);
    }
    case SuccessSpec::Type::kJoint: {
      const int a = world.ArticulatedIndex(s.articulated);
      if (world.ArticulatedJointPosition(a, s.joint) < s.min_position) return false;
      return !s.released || !world.Touching(sim::BodyRef::Articulated(a), sim::BodyRef::Gripper(),
                                            s.contact_distance);
    }
    case SuccessSpec::Type::kUpright: {
      const int i = world.ObjectIndex(s.object);
      return tilt_ok(i) && at_rest(i) && released(i);
    }
    case SuccessSpec::Type::kInside: {
      const int i = world.ObjectIndex(s.object);
      const int t = world.ObjectIndex(s.target);
      ContainerInterior c;
      if (!Interior(world.spec().objects[t], &c)) {
        throw InternalError("Success: inside: '" + s.target + "' is no container");
      }
      const Eigen::Vector3d p_C =
          world.ObjectPose(t).inverse() * world.ObjectPose(i).translation();
      const bool over =
          c.rectangular
              ? (p_C.head<2>().cwiseAbs().array() <=
                 (c.half_extent - Eigen::Vector2d::Constant(s.footprint_margin)).array())
                    .all()
              : p_C.head<2>().norm() <= c.radius - s.footprint_margin;
      const double z = p_C.z() + world.object_geometry(t).com_height;  // above its bottom
      return over && z >= c.floor && z <= c.rim && at_rest(i) && released(i);
    }
    case SuccessSpec::Type::kCover: {
      const int i = world.ObjectIndex(s.object);
      const int t = world.ObjectIndex(s.target);
      if (CoveredFraction(world, i, t) < s.min_fraction || !tilt_ok(i)) return false;
      const double bottom = world.ObjectPose(i).translation().z() - world.object_geometry(i).com_height;
      const double rim = world.ObjectPose(t).translation().z() - world.object_geometry(t).com_height +
                         ObjectHeight(world.spec().objects[t]);
      return std::abs(bottom - rim) <= s.max_gap && at_rest(i) && released(i);
    }
    case SuccessSpec::Type::kAll: {
      for (const SuccessSpec& c : s.all) {
        if (!Success(c, world)) return false;
      }
      return !s.all.empty();
    }
  }
  throw InternalError("Success: unknown predicate type");
}

bool Success(const TaskSpec& task, const sim::World& world) { return Success(task.success, world); }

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
