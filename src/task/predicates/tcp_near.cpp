// tcp_near: the TCP within `radius` of an object's centre of mass or of a link of an articulated
// object (a stage: the gripper reached what it must grasp).
#include "builtin.hpp"

namespace axisbench::task::predicates {
namespace {

const core::FieldList<TcpNearParams>& Fields() {
  static const core::FieldList<TcpNearParams> list =
      core::FieldList<TcpNearParams>()
          .String("object", &TcpNearParams::object, core::kAnyString,
                  "an object of the task (or give articulated and link)")
          .When([](const TcpNearParams& p) { return !p.object.empty(); })
          .String("articulated", &TcpNearParams::articulated, core::kAnyString,
                  "an articulated object of the task")
          .When([](const TcpNearParams& p) { return !p.articulated.empty(); })
          .String("link", &TcpNearParams::link, core::kAnyString,
                  "with articulated: the link whose origin is the point")
          .When([](const TcpNearParams& p) { return !p.articulated.empty(); })
          .Number("radius", &TcpNearParams::radius, core::Range::Closed(1e-3, kMaxObjectSize), "m")
          .Required();
  return list;
}

void Resolve(const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
  const TcpNearParams& p = s.Params<TcpNearParams>();
  const int a = RequireObjectOrArticulated(task, p.object, p.articulated, scope);
  if (a < 0) {
    if (!p.link.empty()) scope.Fail("link", "only with `articulated`");
    return;
  }
  if (p.link.empty()) scope.Fail("link", "required with `articulated`");
  RequireArticulatedLink(task, a, p.link, scope, "link");
}

}  // namespace

PredicateType TcpNear() {
  return PredicateRow<TcpNearParams>(
      "tcp_near", "the TCP within `radius` of `object` (or of `link` of `articulated`)", Fields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const TcpNearParams& p = s.Params<TcpNearParams>();
        const Eigen::Vector3d point =
            p.object.empty()
                ? w.ArticulatedLinkPose(w.ArticulatedIndex(p.articulated), p.link).translation()
                : w.ObjectPose(w.ObjectIndex(p.object)).translation();
        return (w.TcpPose().translation() - point).norm() <= p.radius;
      },
      Resolve);
}

}  // namespace axisbench::task::predicates
