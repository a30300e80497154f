// released: the gripper off an object.
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<ReleasedParams>& Fields() {
  static const core::FieldList<ReleasedParams> list =
      core::FieldList<ReleasedParams>()
          .String("object", &ReleasedParams::object, core::kAnyString, "an object of the task")
          .Required();
  return list;
}

}  // namespace

PredicateType ReleasedRow() {
  return PredicateRow<ReleasedParams>(
      "released", "the gripper does not touch `object`", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        return Released(w, w.ObjectIndex(s.Params<ReleasedParams>().object), s.contact_distance);
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        RequireObject(task, s.Params<ReleasedParams>().object, scope, "object");
      });
}

}  // namespace axisbench::task::predicates
