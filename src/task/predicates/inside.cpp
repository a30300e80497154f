// inside: `object`'s COM in container `target`'s inner volume (ContainerInterior), at rest,
// released.
#include "axisbench/core/error.hpp"
#include "axisbench/task/placement.hpp"
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<InsideParams>& Fields() {
  static const core::FieldList<InsideParams> list =
      core::FieldList<InsideParams>()
          .String("object", &InsideParams::object, core::kAnyString, "an object of the task")
          .Required()
          .String("target", &InsideParams::target, core::kAnyString,
                  "a container of the task (basket, pot, bowl)")
          .Required()
          .Number("footprint_margin", &InsideParams::footprint_margin,
                  core::Range::Closed(-kMaxMargin, kMaxMargin),
                  "m the inner footprint is shrunk by")
          .Number("max_speed", &InsideParams::max_speed, core::Range::Closed(kMinSpeed, kMaxSpeed),
                  "m/s, COM speed at rest");
  return list;
}

void Resolve(const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
  const InsideParams& p = s.Params<InsideParams>();
  RequireObject(task, p.object, scope, "object");
  RequireTarget(task, p.object, p.target, scope);
  const TaskObject& c = task.objects[task.ObjectIndex(p.target)];
  ContainerInterior interior;
  if (!Interior(c.spec, &interior)) {
    scope.Fail("target", "'" + p.target + "' is a " + sim::ObjectShapeName(c.spec.shape) +
                             ", not a container (basket, pot, bowl)");
  }
}

bool Satisfied(const SuccessSpec& s, const sim::World& w) {
  const InsideParams& p = s.Params<InsideParams>();
  const int i = w.ObjectIndex(p.object);
  const int t = w.ObjectIndex(p.target);
  ContainerInterior c;
  if (!Interior(w.spec().objects[t], &c)) {
    throw InternalError("Success: inside: '" + p.target + "' is no container");
  }
  const Eigen::Vector3d p_C = w.ObjectPose(t).inverse() * w.ObjectPose(i).translation();
  const bool over = c.rectangular
                        ? (p_C.head<2>().cwiseAbs().array() <=
                           (c.half_extent - Eigen::Vector2d::Constant(p.footprint_margin)).array())
                              .all()
                        : p_C.head<2>().norm() <= c.radius - p.footprint_margin;
  const double z = p_C.z() + w.object_geometry(t).com_height;  // above its bottom
  return over && z >= c.floor && z <= c.rim && AtRest(w, i, p.max_speed) &&
         Released(w, i, s.contact_distance);
}

}  // namespace

PredicateType Inside() {
  return PredicateRow<InsideParams>("inside", "`object` at rest in container `target`, released",
                                    Fields(), Satisfied, Resolve,
                                    [](const SuccessSpec& s, const TaskSpec&) {
                                      const InsideParams& p = s.Params<InsideParams>();
                                      ExpertRole r;
                                      r.plan = ExpertPlan::kPickAndPlace;
                                      r.object = p.object;
                                      r.target = p.target;
                                      r.into_container = true;
                                      return r;
                                    });
}

}  // namespace axisbench::task::predicates
