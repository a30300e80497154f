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
// The stage predicates (tasks/stages/).
PredicateType TcpNear();
PredicateType Grasped();
PredicateType Over();
PredicateType ReleasedRow();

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

// Throws at `key` unless `link` is a link of articulated object `articulated` (an index into
// task.articulated) in its URDF.
void RequireArticulatedLink(const TaskSpec& task, int articulated, const std::string& link,
                            const core::FieldScope& scope, const char* key);

// Checks that exactly one of `object` (an object of the task) and `articulated` (an articulated
// object of the task) is given; returns the articulated object's index, or -1 for an object.
int RequireObjectOrArticulated(const TaskSpec& task, const std::string& object,
                               const std::string& articulated, const core::FieldScope& scope);

// The fields of a predicate about an object over a target (place, over): object, target,
// target_link and target_radius (an articulated target), footprint_margin.
template <typename P>
core::FieldList<P> TargetFields() {
  return core::FieldList<P>()
      .String("object", &P::object, core::kAnyString, "an object of the task")
      .Required()
      .String("target", &P::target, core::kAnyString,
              "an object, or an articulated object with target_link")
      .Required()
      .String("target_link", &P::target_link, core::kAnyString,
              "articulated target: the link at the disc's centre")
      .When([](const P& p) { return !p.target_link.empty(); })
      .Number("target_radius", &P::target_radius, core::Range::Closed(1e-3, kMaxObjectSize),
              "articulated target: m, the disc's radius")
      .When([](const P& p) { return !p.target_link.empty(); })
      .Number("footprint_margin", &P::footprint_margin, core::Range::Closed(-kMaxMargin, kMaxMargin),
              "m the footprint is shrunk by");
}

// The reference checks of TargetFields: the object, and the target (an object other than it, or
// an articulated object with a target_link of its URDF and a target_radius).
void ResolveTarget(const std::string& object, const std::string& target,
                   const std::string& target_link, const TaskSpec& task,
                   const core::FieldScope& scope);

// Object i's COM over the target's footprint (a task object's disc or rotated rectangle shrunk
// by margin, or the disc of target_radius - margin about target_link of an articulated target).
bool OverTarget(const sim::World& w, int i, const std::string& target,
                const std::string& target_link, double target_radius, double margin);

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
