#include "axisbench/eval/bench_closed_loop.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "axisbench/eval/evaluate.hpp"
#include "axisbench/policy/local_server.hpp"

namespace axisbench::eval {

std::vector<ClosedLoopBenchRow> BenchClosedLoop(const ClosedLoopBenchOptions& options) {
  namespace fs = std::filesystem;
  policy::LocalServerOptions server_options;
  server_options.args = {"--policy", "zero"};
  policy::LocalPolicyServer server(server_options);
  const fs::path dir = fs::temp_directory_path() / ("axb_bench_loop_" + std::to_string(getpid()));
  std::vector<ClosedLoopBenchRow> rows;
  for (int w : options.workers) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const int n = std::max(options.episodes, w);
    core::Json sweep = {{"name", "bench"},
                        {"grid", {{"object", "bowl"}, {"nx", n}, {"ny", 1},
                                  {"center", {0.5, 0.0}}, {"extent", {0.3, 0.3}}}},
                        {"max_steps", options.max_steps},
                        {"replan_steps", 1}};
    core::WriteJsonFile(dir / "sweep.json", sweep);
    EvalOptions eo;
    eo.task = options.task;
    eo.sweep = dir / "sweep.json";
    eo.out = dir / "run";
    eo.policy_url = server.url();
    eo.workers = w;
    eo.progress = false;
    const auto t0 = std::chrono::steady_clock::now();
    RunEvaluation(eo);
    ClosedLoopBenchRow row;
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& e : ReadEpisodes(eo.out)) row.steps += e["steps"].get<int>();
    row.workers = w;
    row.control_steps_per_s = row.steps / row.wall_s;
    row.control_steps_per_s_per_worker = row.control_steps_per_s / w;
    rows.push_back(row);
  }
  fs::remove_all(dir);
  return rows;
}

}  // namespace axisbench::eval
