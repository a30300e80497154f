#include "axisbench/eval/bench_closed_loop.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/eval/evaluate.hpp"
#include "axisbench/policy/bench.hpp"
#include "axisbench/policy/local_server.hpp"

namespace axisbench::eval {

std::vector<ClosedLoopBenchRow> BenchClosedLoop(const ClosedLoopBenchOptions& options) {
  namespace fs = std::filesystem;
  std::unique_ptr<policy::LocalPolicyServer> server;
  if (options.server) {
    policy::LocalServerOptions server_options;
    server_options.args = {"--policy", "zero"};
    server = std::make_unique<policy::LocalPolicyServer>(server_options);
  }
  const fs::path dir = fs::temp_directory_path() / ("axb_bench_loop_" + std::to_string(getpid()));
  std::vector<ClosedLoopBenchRow> rows;
  const auto run = [&](const std::string& name, int w, const EvalOptions& base) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const int n = std::max(options.episodes, w);
    core::Json sweep = {{"name", "bench"},
                        {"grid", {{"object", "bowl"}, {"nx", n}, {"ny", 1},
                                  {"center", {0.5, 0.0}}, {"extent", {0.3, 0.3}}}},
                        {"max_steps", options.max_steps},
                        {"replan_steps", 1}};
    core::WriteJsonFile(dir / "sweep.json", sweep);
    EvalOptions eo = base;
    eo.task = options.task;
    eo.sweep = dir / "sweep.json";
    eo.out = dir / "run";
    eo.workers = w;
    eo.progress = false;
    const auto t0 = std::chrono::steady_clock::now();
    RunEvaluation(eo);
    ClosedLoopBenchRow row;
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& e : ReadEpisodes(eo.out)) row.steps += e["steps"].get<int>();
    row.policy = name;
    row.workers = w;
    row.control_steps_per_s = row.steps / row.wall_s;
    row.control_steps_per_s_per_worker = row.control_steps_per_s / w;
    rows.push_back(row);
  };
  if (server) {
    EvalOptions eo;
    eo.policy_url = server->url();
    for (int w : options.workers) run("reference_server", w, eo);
  }
  if (options.null_policy) {
    EvalOptions eo;
    eo.in_process_policy = [] { return std::make_unique<policy::NullPolicy>(); };
    for (int w : options.workers) run("null_in_process", w, eo);
  }
  fs::remove_all(dir);
  return rows;
}

double Speedup(const std::vector<ClosedLoopBenchRow>& rows, const std::string& policy,
               int workers) {
  double one = 0, many = 0;
  for (const auto& r : rows) {
    if (r.policy != policy) continue;
    if (r.workers == 1) one = r.control_steps_per_s;
    if (r.workers == workers) many = r.control_steps_per_s;
  }
  return one > 0 && many > 0 ? many / one : 0.0;
}

}  // namespace axisbench::eval
