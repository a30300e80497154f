// joint: a joint of an articulated object at min_position or beyond (and, with released, the
// gripper off the articulated object).
#include "axisbench/core/resources.hpp"
#include "axisbench/sim/urdf.hpp"
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<JointParams>& Fields() {
  static const core::FieldList<JointParams> list =
      core::FieldList<JointParams>()
          .String("articulated", &JointParams::articulated, core::kAnyString,
                  "an articulated object of the task")
          .Required()
          .String("joint", &JointParams::joint, core::kAnyString, "a movable joint of its URDF")
          .Required()
          .Number("min_position", &JointParams::min_position, core::Range::Closed(-100.0, 100.0),
                  "m (prismatic) or rad (revolute)")
          .Required()
          .Bool("released", &JointParams::released,
                "the gripper must not touch the articulated object");
  return list;
}

void Resolve(const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
  const JointParams& p = s.Params<JointParams>();
  const int i = task.ArticulatedIndex(p.articulated);
  if (i < 0) {
    scope.Fail("articulated",
               "no articulated object named '" + p.articulated + "' in `articulated`");
  }
  const auto urdf = core::ResolveResource(task.articulated[i].spec.urdf);
  const sim::RobotModel model = sim::LoadUrdf(urdf);
  bool movable = false;
  for (const auto& jt : model.joints) movable = movable || (jt.name == p.joint && jt.movable());
  if (!movable) scope.Fail("joint", "no movable joint '" + p.joint + "' in " + urdf.string());
}

}  // namespace

PredicateType Joint() {
  return PredicateRow<JointParams>(
      "joint", "joint `joint` of `articulated` at min_position or beyond", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const JointParams& p = s.Params<JointParams>();
        const int a = w.ArticulatedIndex(p.articulated);
        if (w.ArticulatedJointPosition(a, p.joint) < p.min_position) return false;
        return !p.released || !w.Touching(sim::BodyRef::Articulated(a), sim::BodyRef::Gripper(),
                                          s.contact_distance);
      },
      Resolve,
      [](const SuccessSpec& s, const TaskSpec&) {
        ExpertRole r;
        r.plan = ExpertPlan::kJoint;
        r.articulated = s.Params<JointParams>().articulated;
        return r;
      });
}

}  // namespace axisbench::task::predicates
