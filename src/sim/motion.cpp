#include "axisbench/sim/motion.hpp"

namespace axisbench::sim {

int MoveTcpTo(World& world, const Eigen::Vector3d& p_W_target, double gripper, double max_step,
              double tolerance, int max_steps) {
  int steps = 0;
  while (steps < max_steps) {
    // Steer the commanded target (not the measured pose) so the path is the straight line.
    const Eigen::Vector3d delta = p_W_target - world.TcpTarget().translation();
    if (delta.norm() < tolerance &&
        (p_W_target - world.TcpPose().translation()).norm() < tolerance) {
      break;
    }
    Action a = Action::Zero();
    a.head<3>() = delta.norm() > max_step ? Eigen::Vector3d(delta * (max_step / delta.norm()))
                                          : delta;
    a[6] = gripper;
    world.Step(a);
    ++steps;
  }
  return steps;
}

void HoldFor(World& world, int steps, double gripper) {
  Action a = Action::Zero();
  a[6] = gripper;
  for (int i = 0; i < steps; ++i) world.Step(a);
}

}  // namespace axisbench::sim
