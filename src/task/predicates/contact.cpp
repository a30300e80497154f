// contact: the gripper within contact_distance of `object`.
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<ContactParams>& Fields() {
  static const core::FieldList<ContactParams> list =
      core::FieldList<ContactParams>()
          .String("object", &ContactParams::object, core::kAnyString, "an object of the task")
          .Required();
  return list;
}

}  // namespace

PredicateType Contact() {
  return PredicateRow<ContactParams>(
      "contact", "the gripper touches `object`", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const int i = w.ObjectIndex(s.Params<ContactParams>().object);
        return w.Touching(sim::BodyRef::Object(i), sim::BodyRef::Gripper(), s.contact_distance);
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        RequireObject(task, s.Params<ContactParams>().object, scope, "object");
      },
      [](const SuccessSpec& s, const TaskSpec&) {
        ExpertRole r;
        r.plan = ExpertPlan::kGraspAndHold;
        r.object = s.Params<ContactParams>().object;
        return r;
      });
}

}  // namespace axisbench::task::predicates
