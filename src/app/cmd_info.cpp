// `axisbench info`: the robot model, its limits and the TCP pose at home.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>

#include "axisbench/core/resources.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/sim/world.hpp"
#include "commands.hpp"

namespace axisbench::app {
namespace {

const char* JointTypeName(sim::JointType t) {
  switch (t) {
    case sim::JointType::kFixed: return "fixed";
    case sim::JointType::kRevolute: return "revolute";
    case sim::JointType::kContinuous: return "continuous";
    case sim::JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

void PrintPose(const char* name, const core::Pose& X) {
  const Eigen::Vector3d p = X.translation();
  const Eigen::Vector3d w = core::AxisAngleFromRotation(X.linear());
  std::printf("%-14s xyz [%.4f, %.4f, %.4f] m  axis-angle [%.4f, %.4f, %.4f] rad\n", name, p.x(),
              p.y(), p.z(), w.x(), w.y(), w.z());
}

void RunInfo(const std::string& urdf) {
  sim::WorldSpec spec;
  if (!urdf.empty()) spec.robot_urdf = urdf;
  const sim::World world(spec);
  const sim::RobotModel& m = world.robot_model();
  std::printf("axisbench %s\nrobot %s (%s)\n", core::Version().c_str(), m.name.c_str(),
              m.source.c_str());
  std::printf("%-22s %-10s %12s %12s %10s %10s %s\n", "joint", "type", "lower", "upper", "effort",
              "velocity", "mimics");
  for (const auto& j : m.joints) {
    if (!j.movable()) continue;
    std::printf("%-22s %-10s %12.4f %12.4f %10.1f %10.3f %s\n", j.name.c_str(),
                JointTypeName(j.type), j.lower, j.upper, j.effort, j.velocity,
                j.mimic ? m.joints[j.mimic->joint].name.c_str() : "");
  }
  std::printf("home q [");
  for (size_t k = 0; k < spec.control.home_q.size(); ++k) {
    std::printf("%s%.4f", k ? ", " : "", spec.control.home_q[k]);
  }
  std::printf("] rad\n");
  PrintPose("tcp at home", world.TcpPose());
  PrintPose("wrist_camera", world.LinkPose("wrist_camera"));
  std::printf("gripper opening %.1f mm, physics %.0f Hz, control %.0f Hz\n",
              1000 * world.FingerPositions().sum(), spec.physics.physics_hz,
              spec.physics.control_hz);
}

}  // namespace

void RegisterInfo(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "print the robot's joints, limits and home TCP pose");
  auto urdf = std::make_shared<std::string>();
  cmd->add_option("--urdf", *urdf, "robot URDF (default robots/ur5e_rg2.urdf)");
  cmd->callback([urdf] { RunInfo(*urdf); });
}

}  // namespace axisbench::app
