#include "axisbench/bench/closed_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "axisbench/core/json.hpp"

#include "axisbench/policy/bench.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/score/report.hpp"

namespace axisbench::bench {

using rollout::EvalOptions;
using rollout::ReadEpisodes;
using rollout::RunEvaluation;

namespace {

namespace fs = std::filesystem;

// Runs `episodes` episodes of `max_steps` control steps (a row of bowl positions across the
// table) with `base`'s policy, workers and batch, in a scratch directory; what it took.
struct SweepRun {
  double wall_s = 0;
  int steps = 0, episodes = 0;
  core::Json timing = core::Json::object();  // the workers' timing files, summed
};

SweepRun RunBenchSweep(const std::string& task, int episodes, int max_steps, EvalOptions eo) {
  const fs::path dir = fs::temp_directory_path() / ("axb_bench_loop_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int n = std::max(episodes, eo.workers);
  core::Json sweep = {{"name", "bench"},
                      {"grid", {{"object", "bowl"}, {"nx", n}, {"ny", 1},
                                {"center", {0.5, 0.0}}, {"extent", {0.3, 0.3}}}},
                      {"max_steps", max_steps},
                      {"replan_steps", 1}};
  core::WriteJsonFile(dir / "sweep.json", sweep);
  eo.task = task;
  eo.sweep = dir / "sweep.json";
  eo.out = dir / "run";
  eo.progress = false;
  eo.record_timing = true;
  const auto t0 = std::chrono::steady_clock::now();
  RunEvaluation(eo, [&](const task::TaskSpec& t) { score::WriteReport({eo.out}, eo.out, &t); });
  SweepRun run;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : ReadEpisodes(eo.out)) {
    run.steps += e["steps"].get<int>();
    ++run.episodes;
  }
  for (const auto& f : fs::directory_iterator(eo.out / "timing")) {
    const core::Json worker = core::ReadJsonFile(f.path());
    for (const auto& [key, value] : worker.items()) {
      run.timing[key] = run.timing.value(key, 0.0) + value.get<double>();
    }
  }
  fs::remove_all(dir);
  return run;
}

// CPU seconds (user + system) a process has used so far, from /proc/PID/stat; 0 if unreadable.
double ProcessCpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

}  // namespace

std::vector<ClosedLoopBenchRow> BenchClosedLoop(const ClosedLoopBenchOptions& options) {
  std::unique_ptr<policy::LocalPolicyServer> server;
  if (options.server) {
    policy::LocalServerOptions server_options;
    server_options.args = {"--policy", "zero"};
    server = std::make_unique<policy::LocalPolicyServer>(server_options);
  }
  std::vector<ClosedLoopBenchRow> rows;
  const auto run = [&](const std::string& name, int w, EvalOptions eo) {
    eo.workers = w;
    const SweepRun r = RunBenchSweep(options.task, options.episodes, options.max_steps, eo);
    ClosedLoopBenchRow row;
    row.wall_s = r.wall_s;
    row.steps = r.steps;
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
  return rows;
}

std::vector<BatchBenchRow> BenchBatch(const BatchBenchOptions& options) {
  struct Server {
    std::string name;
    std::vector<std::string> args;
  };
  const std::string max_batch =
      std::to_string(*std::max_element(options.batches.begin(), options.batches.end()));
  std::vector<Server> servers;
  if (options.latency_ms > 0) {
    char name[64];
    std::snprintf(name, sizeof name, "simulated_%gms", options.latency_ms);
    servers.push_back({name, {"--policy", "zero", "--latency-ms", std::to_string(options.latency_ms)}});
  }
  if (!options.checkpoint.empty()) {
    servers.push_back({"bc", {"--policy", "bc", "--checkpoint", options.checkpoint}});
  }
  std::vector<BatchBenchRow> rows;
  const auto add = [&](const std::string& name, int w, int k, EvalOptions eo, int server_pid) {
    eo.workers = w;
    eo.batch = k;
    const double cpu0 = server_pid > 0 ? ProcessCpuSeconds(server_pid) : 0.0;
    const SweepRun r = RunBenchSweep(options.task, options.episodes, options.max_steps, eo);
    BatchBenchRow row;
    row.server = name;
    row.workers = w;
    row.batch = k;
    row.episodes = r.episodes;
    row.steps = r.steps;
    row.wall_s = r.wall_s;
    row.episodes_per_min = r.episodes / r.wall_s * 60;
    row.control_steps_per_s = r.steps / r.wall_s;
    row.advance_s = r.timing.value("advance_s", 0.0);
    row.observation_s = r.timing.value("observation_s", 0.0);
    row.submit_s = r.timing.value("submit_s", 0.0);
    row.collect_s = r.timing.value("collect_s", 0.0);
    row.worker_cpu_s = r.timing.value("cpu_s", 0.0);
    row.server_cpu_s = server_pid > 0 ? ProcessCpuSeconds(server_pid) - cpu0 : 0.0;
    rows.push_back(row);
  };
  for (const Server& s : servers) {
    policy::LocalServerOptions server_options;
    server_options.args = s.args;
    server_options.args.insert(server_options.args.end(), {"--max-batch", max_batch});
    const policy::LocalPolicyServer server(server_options);
    EvalOptions eo;
    eo.policy_url = server.url();
    for (int w : options.workers) {
      for (int k : options.batches) add(s.name, w, k, eo, server.pid());
    }
  }
  if (options.null_policy) {
    EvalOptions eo;
    eo.in_process_policy = [] { return std::make_unique<policy::NullPolicy>(); };
    for (int w : options.workers) add("null_in_process", w, 1, eo, -1);
  }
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

}  // namespace axisbench::bench
