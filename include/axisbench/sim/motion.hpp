#pragma once
// Motion primitives that drive a World through its action interface (exactly the path a
// policy's action takes), and a scripted reach-grasp-lift built from them.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/sim/world.hpp"

namespace axisbench::sim {

// Steps the world with straight-line TCP moves of at most `max_step` metres per control step
// toward `p_W_target` (orientation held), gripper command `gripper`, until within
// `tolerance` m of it or `max_steps` steps. Returns the steps taken.
int MoveTcpTo(World& world, const Eigen::Vector3d& p_W_target, double gripper, double max_step,
              double tolerance, int max_steps);

// Steps the world `steps` times with zero motion and gripper command `gripper`.
void HoldFor(World& world, int steps, double gripper);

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

// Reaches object `object` from above, grasps, lifts by lift_height, holds, then opens.
GraspLiftReport RunGraspLift(World& world, int object, const GraspLiftOptions& options = {});

}  // namespace axisbench::sim
