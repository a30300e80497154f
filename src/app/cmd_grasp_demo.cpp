// `axisbench grasp-demo`: a scripted reach-grasp-lift that prints what happened.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "axisbench/core/error.hpp"
#include "axisbench/sim/motion.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterGraspDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand("grasp-demo", "scripted reach, grasp, lift and release");
  auto shape = std::make_shared<std::string>("box");
  cmd->add_option("--object", *shape, "box | cylinder | sphere")
      ->check(CLI::IsMember({"box", "cylinder", "sphere"}));
  cmd->callback([shape] {
    sim::ObjectSpec o;
    o.name = *shape;
    o.shape = sim::ParseObjectShape(*shape, "--object");
    o.size = o.shape == sim::ObjectShape::kBox ? Eigen::Vector3d::Constant(0.04)
                                               : Eigen::Vector3d(0.03, 0.03, 0.08);
    o.xy = {0.5, 0.08};
    sim::WorldSpec spec;
    spec.objects = {o};
    sim::World world(spec);
    const sim::GraspLiftReport r = sim::RunGraspLift(world, 0);
    for (const auto& line : r.log) std::printf("  %s\n", line.c_str());
    const bool ok = r.contact && r.lifted > 0.15 && r.max_slip < 0.005;
    std::printf("grasp-demo %s: %s lifted %.1f mm, slip %.2f mm over %.1f s simulated\n",
                ok ? "succeeded" : "FAILED", shape->c_str(), 1000 * r.lifted, 1000 * r.max_slip,
                world.time());
    if (!ok) throw Error("grasp-demo: the scripted grasp did not hold");
  });
}

}  // namespace axisbench::app
