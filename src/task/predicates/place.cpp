// place: `object`'s COM over `target`'s footprint (a task object's disc or rotated rectangle,
// or a disc about a link of an articulated object), at rest, released.
#include "axisbench/task/placement.hpp"
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

using core::FieldScope;
using core::Range;

const core::FieldList<PlaceParams>& Fields() {
  static const core::FieldList<PlaceParams> list =
      TargetFields<PlaceParams>().Number("max_speed", &PlaceParams::max_speed,
                                         Range::Closed(kMinSpeed, kMaxSpeed),
                                         "m/s, COM speed at rest");
  return list;
}

// Whether p_W lies over the target's footprint (about its body z axis) shrunk by margin.
bool OverFootprint(const sim::ObjectSpec& target, const core::Pose& X_WT,
                   const Eigen::Vector3d& p_W, double margin) {
  const Eigen::Vector3d p_T = X_WT.inverse() * p_W;
  if (target.shape == sim::ObjectShape::kBox) {
    const Eigen::Vector2d half = 0.5 * target.size.head<2>() - Eigen::Vector2d::Constant(margin);
    return std::abs(p_T.x()) <= half.x() && std::abs(p_T.y()) <= half.y();
  }
  return p_T.head<2>().norm() <= FootprintRadius(target) - margin;
}

bool Satisfied(const SuccessSpec& s, const sim::World& w) {
  const PlaceParams& p = s.Params<PlaceParams>();
  const int i = w.ObjectIndex(p.object);
  return OverTarget(w, i, p.target, p.target_link, p.target_radius, p.footprint_margin) &&
         AtRest(w, i, p.max_speed) && Released(w, i, s.contact_distance);
}

}  // namespace

void ResolveTarget(const std::string& object, const std::string& target,
                   const std::string& target_link, const TaskSpec& task, const FieldScope& scope) {
  RequireObject(task, object, scope, "object");
  const bool reading = scope.json() != nullptr;
  if (const int a = task.ArticulatedIndex(target); a >= 0) {
    // A disc about a link of an articulated object (a stove's burner).
    if (reading && !scope.Given("target_link"))
      scope.Fail("target_link", "required key is missing");
    if (target_link.empty()) scope.Fail("target_link", "must not be empty");
    RequireArticulatedLink(task, a, target_link, scope, "target_link");
    if (reading && !scope.Given("target_radius")) {
      scope.Fail("target_radius", "required key is missing");
    }
    return;
  }
  if (task.ObjectIndex(target) < 0) {
    scope.Fail("target", "no object named '" + target + "' in `objects` or `articulated`");
  }
  for (const char* key : {"target_link", "target_radius"}) {
    if (scope.Given(key)) scope.Fail(key, "only for a target that names an articulated object");
  }
  if (!target_link.empty()) {
    scope.Fail("target_link", "only for a target that names an articulated object");
  }
  RequireTarget(task, object, target, scope);
}

bool OverTarget(const sim::World& w, int i, const std::string& target,
                const std::string& target_link, double target_radius, double margin) {
  if (!target_link.empty()) {
    const core::Pose X_WL = w.ArticulatedLinkPose(w.ArticulatedIndex(target), target_link);
    const Eigen::Vector2d d =
        w.ObjectPose(i).translation().head<2>() - X_WL.translation().head<2>();
    return d.norm() <= target_radius - margin;
  }
  const int t = w.ObjectIndex(target);
  return OverFootprint(w.spec().objects[t], w.ObjectPose(t), w.ObjectPose(i).translation(), margin);
}

PredicateType Place() {
  return PredicateRow<PlaceParams>("place", "`object` at rest over `target`'s footprint, released",
                                   Fields(), Satisfied,
                                   [](const SuccessSpec& s, const TaskSpec& task,
                                      const FieldScope& scope) {
                                     const PlaceParams& p = s.Params<PlaceParams>();
                                     ResolveTarget(p.object, p.target, p.target_link, task, scope);
                                   },
                                   [](const SuccessSpec& s, const TaskSpec&) {
                                     const PlaceParams& p = s.Params<PlaceParams>();
                                     ExpertRole r;
                                     r.plan = ExpertPlan::kPickAndPlace;
                                     r.object = p.object;
                                     r.target = p.target;
                                     r.target_link = p.target_link;
                                     return r;
                                   });
}

}  // namespace axisbench::task::predicates
