#pragma once
// A scripted reach-grasp-lift built from the motion primitives (sim/motion.hpp): the world
// tests' check that grasps hold. Test code only.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/sim/motion.hpp"
#include "axisbench/sim/world.hpp"

namespace axisbench::sim {

struct GraspLiftOptions {
  double approach_height = 0.10;  // m above the grasp point before descending
  double grasp_height = -1.0;     // m above the table for the TCP; < 0: object COM height
  double lift_height = 0.20;      // m
  double hold_time = 5.0;         // s held at the top
  double max_step = 0.02;         // m per control step
  int close_steps = 8;            // control steps to close the gripper
};

struct GraspLiftReport {
  bool contact = false;      // gripper touched the object after closing
  double lifted = 0.0;       // object COM rise at the top, m
  double max_slip = 0.0;     // largest motion of the object relative to the TCP while held, m
  double fell_after_open = 0.0;  // object COM drop after the gripper opened at the top, m
  Eigen::Vector2d finger_positions = Eigen::Vector2d::Zero();  // at the end of the hold, m
  std::vector<std::string> log;  // one line per phase
};

namespace grasp_lift_detail {
inline std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}
}  // namespace grasp_lift_detail

// Reaches object `object` from above, grasps, lifts by lift_height, holds, then opens.
inline GraspLiftReport RunGraspLift(World& world, int object, const GraspLiftOptions& o = {}) {
  using grasp_lift_detail::Fmt;
  constexpr double kReachTolerance = 0.002;  // m
  constexpr int kMaxMoveSteps = 200;
  GraspLiftReport r;
  const double top = world.spec().table.top_z();
  const Eigen::Vector3d p0 = world.ObjectPose(object).translation();
  const double grasp_z =
      top + (o.grasp_height >= 0 ? o.grasp_height : world.object_geometry(object).com_height);
  const Eigen::Vector3d grasp(p0.x(), p0.y(), grasp_z);
  const Eigen::Vector3d above = grasp + Eigen::Vector3d(0, 0, o.approach_height);

  int n = MoveTcpTo(world, above, -1.0, o.max_step, kReachTolerance, kMaxMoveSteps);
  r.log.push_back(Fmt("approach: %.0f steps to (%.3f, %.3f)", n, above.x(), above.y()));
  n = MoveTcpTo(world, grasp, -1.0, o.max_step / 2, kReachTolerance, kMaxMoveSteps);
  r.log.push_back(Fmt("descend: %.0f steps to z = %.3f m", n, grasp_z));
  HoldFor(world, o.close_steps, 1.0);
  r.contact = world.Touching(BodyRef::Object(object), BodyRef::Gripper());
  r.log.push_back(Fmt("close: fingers %.1f mm apart, contact ", 1000 * world.FingerPositions().sum()) +
                  (r.contact ? "yes" : "no"));
  n = MoveTcpTo(world, grasp + Eigen::Vector3d(0, 0, o.lift_height), 1.0, o.max_step,
                kReachTolerance, kMaxMoveSteps);
  r.lifted = world.ObjectPose(object).translation().z() - p0.z();
  r.log.push_back(Fmt("lift: %.0f steps, object up %.1f mm", n, 1000 * r.lifted));

  auto object_in_tcp = [&] {
    return Eigen::Vector3d(world.TcpPose().inverse() * world.ObjectPose(object).translation());
  };
  const Eigen::Vector3d held0 = object_in_tcp();
  const int hold_steps = static_cast<int>(std::lround(o.hold_time / world.control_period()));
  for (int i = 0; i < hold_steps; ++i) {
    HoldFor(world, 1, 1.0);
    r.max_slip = std::max(r.max_slip, (object_in_tcp() - held0).norm());
  }
  r.finger_positions = world.FingerPositions();
  r.log.push_back(Fmt("hold: %.1f s, max slip %.2f mm", o.hold_time, 1000 * r.max_slip));

  const double z_top = world.ObjectPose(object).translation().z();
  HoldFor(world, static_cast<int>(std::lround(1.0 / world.control_period())), -1.0);
  r.fell_after_open = z_top - world.ObjectPose(object).translation().z();
  r.log.push_back(Fmt("open: object fell %.1f mm", 1000 * r.fell_after_open));
  return r;
}

}  // namespace axisbench::sim
