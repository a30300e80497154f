#pragma once
// The built-in predicate rows (one file each in this folder) and the helpers they share.

#include <cmath>
#include <string>

#include "axisbench/core/fields.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/predicate.hpp"
#include "axisbench/task/predicates.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task::predicates {

PredicateType Contact();
PredicateType Lift();
PredicateType Place();
PredicateType Joint();
PredicateType Upright();
PredicateType Inside();
PredicateType Cover();
PredicateType All();

// Bounds the rows' field lists share (values outside are typos, not experiments).
inline constexpr double kMaxHeight = 2.0;      // m, heights above the table
inline constexpr double kMaxObjectSize = 1.0;  // m
inline constexpr double kMinSpeed = 1e-6;      // m/s, the least "at rest" threshold
inline constexpr double kMaxSpeed = 10.0;      // m/s
inline constexpr double kMaxMargin = 0.1;      // m, footprint margins either way
inline constexpr double kMaxTiltDeg = 90.0;

// Throws at `key` unless `name` is an object of the task.
void RequireObject(const TaskSpec& task, const std::string& name, const core::FieldScope& scope,
                   const char* key);
// The same for a target, which must also differ from `object`.
void RequireTarget(const TaskSpec& task, const std::string& object, const std::string& target,
                   const core::FieldScope& scope);

// The gripper is not within contact_distance of object i.
inline bool Released(const sim::World& w, int i, double contact_distance) {
  return !w.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), contact_distance);
}
// Object i's COM is slower than max_speed.
inline bool AtRest(const sim::World& w, int i, double max_speed) {
  return w.ObjectLinearVelocity(i).norm() < max_speed;
}
// Object i's body z axis is within max_tilt_deg of world +z.
inline bool TiltWithin(const sim::World& w, int i, double max_tilt_deg) {
  return w.ObjectPose(i).linear()(2, 2) >= std::cos(max_tilt_deg * M_PI / 180.0);
}

}  // namespace axisbench::task::predicates
