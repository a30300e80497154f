#pragma once
// Motion primitives that drive a World through its action interface (exactly the path a
// policy's action takes).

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

}  // namespace axisbench::sim
