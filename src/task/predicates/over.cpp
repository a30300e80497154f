// over: an object's COM over a target's footprint, wherever it is held (a stage of pick and
// place: carried to the target, not yet set down).
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<OverParams>& Fields() {
  static const core::FieldList<OverParams> list = TargetFields<OverParams>();
  return list;
}

}  // namespace

PredicateType Over() {
  return PredicateRow<OverParams>(
      "over", "`object`'s COM over `target`'s footprint", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const OverParams& p = s.Params<OverParams>();
        return OverTarget(w, w.ObjectIndex(p.object), p.target, p.target_link, p.target_radius,
                          p.footprint_margin);
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        const OverParams& p = s.Params<OverParams>();
        ResolveTarget(p.object, p.target, p.target_link, task, scope);
      });
}

}  // namespace axisbench::task::predicates
