// `axisbench bench stages`: the per-step cost of tracking a task's stages.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/bench/stages.hpp"
#include "commands.hpp"

namespace axisbench::app {

void RegisterBenchStages(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "stages", "per control step: the stage checks against the step itself (scripted expert)");
  auto opts = std::make_shared<bench::StageBenchOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--task", opts->tasks, "task file(s); default: every task with stages");
  cmd->add_option("--repeats", opts->repeats, "episodes per task (the median is reported)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([opts, json] {
    const auto rows = bench::BenchStages(*opts);
    double worst = 0.0;
    for (const auto& r : rows) worst = std::max(worst, r.fraction);
    if (*json) {
      nlohmann::json tasks = nlohmann::json::array();
      for (const auto& r : rows) {
        tasks.push_back({{"task", r.task}, {"stages", r.stages}, {"steps", r.steps},
                         {"step_us", r.step_us}, {"stage_check_us", r.stage_us},
                         {"stage_check_fraction", r.fraction}});
      }
      std::cout << nlohmann::json{{"benchmark", "stages"},
                                  {"max_stage_check_fraction", worst},
                                  {"tasks", tasks},
                                  {"settings", {{"repeats", opts->repeats}, {"threads", 1}}}}
                       .dump()
                << "\n";
      return;
    }
    std::printf("stage checks per control step (scripted expert, median of %d episodes, 1 thread)\n",
                opts->repeats);
    std::printf("  %-18s %6s %6s %12s %14s %9s\n", "task", "stages", "steps", "step (us)",
                "stages (us)", "share");
    for (const auto& r : rows) {
      std::printf("  %-18s %6d %6d %12.1f %14.2f %8.2f%%\n", r.task.c_str(), r.stages, r.steps,
                  r.step_us, r.stage_us, 100 * r.fraction);
    }
    std::printf("  largest share %.2f%% of a control step\n", 100 * worst);
  });
}

}  // namespace axisbench::app
