// cover: `object` (a lid) covers min_fraction of `target`'s opening, level within max_tilt_deg,
// seated within max_gap of the rim, at rest, released.
#include "axisbench/task/placement.hpp"
#include "axisbench/task/success.hpp"
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<CoverParams>& Fields() {
  static const core::FieldList<CoverParams> list =
      core::FieldList<CoverParams>()
          .String("object", &CoverParams::object, core::kAnyString, "the lid, an object")
          .Required()
          .String("target", &CoverParams::target, core::kAnyString, "the covered object")
          .Required()
          .Number("min_fraction", &CoverParams::min_fraction, core::Range::Closed(1e-3, 1.0),
                  "fraction of the opening's area under the lid disc")
          .Number("max_tilt_deg", &CoverParams::max_tilt_deg, core::Range::Closed(0.0, kMaxTiltDeg),
                  "degrees from vertical")
          .Number("max_gap", &CoverParams::max_gap, core::Range::Closed(0.0, 0.1),
                  "m, lid bottom from the rim")
          .Number("max_speed", &CoverParams::max_speed, core::Range::Closed(kMinSpeed, kMaxSpeed),
                  "m/s, COM speed at rest");
  return list;
}

bool Satisfied(const SuccessSpec& s, const sim::World& w) {
  const CoverParams& p = s.Params<CoverParams>();
  const int i = w.ObjectIndex(p.object);
  const int t = w.ObjectIndex(p.target);
  if (CoveredFraction(w, i, t) < p.min_fraction || !TiltWithin(w, i, p.max_tilt_deg)) return false;
  const double bottom = w.ObjectPose(i).translation().z() - w.object_geometry(i).com_height;
  const double rim = w.ObjectPose(t).translation().z() - w.object_geometry(t).com_height +
                     ObjectHeight(w.spec().objects[t]);
  return std::abs(bottom - rim) <= p.max_gap && AtRest(w, i, p.max_speed) &&
         Released(w, i, s.contact_distance);
}

}  // namespace

PredicateType Cover() {
  return PredicateRow<CoverParams>(
      "cover", "lid `object` seated over `target`'s opening, released", Fields(), Satisfied,
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        const CoverParams& p = s.Params<CoverParams>();
        RequireObject(task, p.object, scope, "object");
        RequireTarget(task, p.object, p.target, scope);
      },
      [](const SuccessSpec& s, const TaskSpec&) {
        const CoverParams& p = s.Params<CoverParams>();
        ExpertRole r;
        r.plan = ExpertPlan::kPickAndPlace;
        r.object = p.object;
        r.target = p.target;
        return r;
      });
}

}  // namespace axisbench::task::predicates
