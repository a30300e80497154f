// `axisbench bench physics`: control steps per second of robot + table + three objects.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/sim/bench_physics.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterBenchPhysics(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("physics", "control steps per second, single thread");
  auto opts = std::make_shared<sim::PhysicsBenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->add_option("--steps", opts->steps, "control steps per repeat")->check(CLI::PositiveNumber);
  cmd->add_option("--repeats", opts->repeats, "repeats (the median is reported)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--solver-iterations", opts->physics.solver_iterations)
      ->check(CLI::PositiveNumber);
  cmd->callback([opts, json] {
    const sim::PhysicsBenchResult r = sim::BenchPhysics(*opts);
    const auto& p = r.options.physics;
    if (*json) {
      nlohmann::json j = {{"benchmark", "physics"},
                          {"control_steps_per_s", r.control_steps_per_s},
                          {"physics_steps_per_s", r.physics_steps_per_s},
                          {"realtime_factor", r.realtime_factor},
                          {"plain_bullet_control_steps_per_s", r.plain_control_steps_per_s},
                          {"harness_over_plain_ratio", r.harness_over_plain},
                          {"plain_matches_harness", r.plain_matches_harness},
                          {"settings",
                           {{"control_hz", p.control_hz},
                            {"physics_hz", p.physics_hz},
                            {"solver_iterations", p.solver_iterations},
                            {"objects", r.num_objects},
                            {"motors", r.num_motors},
                            {"steps", r.options.steps},
                            {"repeats", r.options.repeats},
                            {"threads", 1}}}};
      std::cout << j.dump() << "\n";
      return;
    }
    std::printf("physics benchmark (robot + table + %d objects, %.0f Hz control, %.0f Hz physics, "
                "%d solver iterations, 1 thread, median of %d x %d steps)\n",
                r.num_objects, p.control_hz, p.physics_hz, p.solver_iterations,
                r.options.repeats, r.options.steps);
    std::printf("  control steps/s  %10.1f\n  physics steps/s  %10.0f\n  realtime factor  %10.1f\n",
                r.control_steps_per_s, r.physics_steps_per_s, r.realtime_factor);
    std::printf(
        "  plain Bullet     %10.1f control steps/s (same world and %d motors, recorded "
        "targets, no harness; %s)\n  harness / plain  %10.3f\n",
        r.plain_control_steps_per_s, r.num_motors,
        r.plain_matches_harness ? "same end state bit for bit" : "END STATE DIFFERS",
        r.harness_over_plain);
  });
}

}  // namespace axisbench::app
