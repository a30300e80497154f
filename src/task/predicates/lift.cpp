// lift: `object`'s centre of mass `height` above its resting height (and, with require_contact,
// the gripper touching it).
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<LiftParams>& Fields() {
  static const core::FieldList<LiftParams> list =
      core::FieldList<LiftParams>()
          .String("object", &LiftParams::object, core::kAnyString, "an object of the task")
          .Required()
          .Number("height", &LiftParams::height, core::Range::Closed(1e-3, kMaxHeight),
                  "m above the resting COM height")
          .Required()
          .Bool("require_contact", &LiftParams::require_contact,
                "the gripper must touch the object too");
  return list;
}

}  // namespace

PredicateType Lift() {
  return PredicateRow<LiftParams>(
      "lift", "`object` lifted `height` above its rest", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const LiftParams& p = s.Params<LiftParams>();
        const int i = w.ObjectIndex(p.object);
        const double rest_z = w.spec().table.top_z() + w.object_geometry(i).com_height;
        if (w.ObjectPose(i).translation().z() - rest_z < p.height) return false;
        return !p.require_contact ||
               w.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        RequireObject(task, s.Params<LiftParams>().object, scope, "object");
      },
      [](const SuccessSpec& s, const TaskSpec&) {
        ExpertRole r;
        r.plan = ExpertPlan::kGraspAndHold;
        r.object = s.Params<LiftParams>().object;
        return r;
      });
}

}  // namespace axisbench::task::predicates
