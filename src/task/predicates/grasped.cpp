// grasped: both fingers on an object (off the table) or on an articulated object.
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<GraspedParams>& Fields() {
  static const core::FieldList<GraspedParams> list =
      core::FieldList<GraspedParams>()
          .String("object", &GraspedParams::object, core::kAnyString,
                  "an object of the task (or give articulated)")
          .When([](const GraspedParams& p) { return !p.object.empty(); })
          .String("articulated", &GraspedParams::articulated, core::kAnyString,
                  "an articulated object of the task (any of its links)")
          .When([](const GraspedParams& p) { return !p.articulated.empty(); })
          .Bool("off_table", &GraspedParams::off_table,
                "the object must not touch the table (a pot tipped up about its edge: false)")
          .When([](const GraspedParams& p) { return !p.object.empty(); });
  return list;
}

void Resolve(const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
  const GraspedParams& p = s.Params<GraspedParams>();
  if (RequireObjectOrArticulated(task, p.object, p.articulated, scope) >= 0 &&
      scope.Given("off_table")) {
    scope.Fail("off_table", "only with `object`");
  }
}

}  // namespace

PredicateType Grasped() {
  return PredicateRow<GraspedParams>(
      "grasped", "both fingers on `object` (off the table) or on `articulated`", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const GraspedParams& p = s.Params<GraspedParams>();
        const sim::BodyRef body = p.object.empty()
                                      ? sim::BodyRef::Articulated(w.ArticulatedIndex(p.articulated))
                                      : sim::BodyRef::Object(w.ObjectIndex(p.object));
        const sim::RobotModel& robot = w.robot_model();
        for (const char* finger : {"left_finger", "right_finger"}) {
          const sim::BodyRef f = sim::BodyRef::RobotLink(robot.LinkIndex(finger));
          if (!w.Touching(f, body, s.contact_distance)) return false;
        }
        return p.object.empty() || !p.off_table ||
               !w.Touching(body, sim::BodyRef::Table(), s.contact_distance);
      },
      Resolve);
}

}  // namespace axisbench::task::predicates
