// upright: `object`'s body z axis within max_tilt_deg of vertical, at rest, released.
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<UprightParams>& Fields() {
  static const core::FieldList<UprightParams> list =
      core::FieldList<UprightParams>()
          .String("object", &UprightParams::object, core::kAnyString, "an object of the task")
          .Required()
          .Number("max_tilt_deg", &UprightParams::max_tilt_deg,
                  core::Range::Closed(0.0, kMaxTiltDeg), "degrees from vertical")
          .Number("max_speed", &UprightParams::max_speed, core::Range::Closed(kMinSpeed, kMaxSpeed),
                  "m/s, COM speed at rest");
  return list;
}

}  // namespace

PredicateType Upright() {
  return PredicateRow<UprightParams>(
      "upright", "`object` upright within max_tilt_deg, at rest, released", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const UprightParams& p = s.Params<UprightParams>();
        const int i = w.ObjectIndex(p.object);
        return TiltWithin(w, i, p.max_tilt_deg) && AtRest(w, i, p.max_speed) &&
               Released(w, i, s.contact_distance);
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        RequireObject(task, s.Params<UprightParams>().object, scope, "object");
      },
      [](const SuccessSpec& s, const TaskSpec& task) {
        ExpertRole r;
        r.plan = ExpertPlan::kTipUpright;
        r.object = s.Params<UprightParams>().object;
        const int i = task.ObjectIndex(r.object);
        if (i < 0 || task.objects[i].spec.shape != sim::ObjectShape::kPot) {
          r.refusal =
              "success: the scripted expert can set upright only a pot (it tips it up by a "
              "handle)";
        }
        return r;
      });
}

}  // namespace axisbench::task::predicates
