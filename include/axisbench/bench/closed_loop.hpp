#pragma once
// Closed-loop throughput: control steps per second of full episodes (render both views and
// cues, encode, query the policy, decode, step the physics), by policy and worker count. Two
// policies: the Python reference server (scripts/serve_policy.py --policy zero, over the
// websocket) and an in-process null policy (policy::NullPolicy: encodes, answers zeros, no
// socket), so that the harness's own scaling is told apart from the server's cost.

#include <string>
#include <vector>

namespace axisbench::bench {

struct ClosedLoopBenchOptions {
  std::string task = "tasks/pick_up_bowl.json";
  std::vector<int> workers = {1, 2};
  bool server = true;       // rows against the reference server
  bool null_policy = true;  // rows against the in-process null policy
  int episodes = 8;    // per worker count (at least one per worker)
  int max_steps = 50;  // control steps per episode
};

struct ClosedLoopBenchRow {
  std::string policy;  // "reference_server" or "null_in_process"
  int workers = 0;
  double control_steps_per_s = 0.0;             // all workers together
  double control_steps_per_s_per_worker = 0.0;
  int steps = 0;
  double wall_s = 0.0;
};

// Runs `episodes` episodes per row: every worker count against the server (started once), then
// against the null policy.
std::vector<ClosedLoopBenchRow> BenchClosedLoop(const ClosedLoopBenchOptions& options = {});

// Batched queries: episodes per minute by batch size (rollout::EvalOptions::batch) and worker count,
// against a simulated server that takes `latency_ms` per request whatever its batch
// (scripts/serve_policy.py --policy zero --latency-ms), against the BC server of `checkpoint`
// when given, and against the in-process null policy (the harness's own ceiling, batch 1).
struct BatchBenchOptions {
  std::string task = "tasks/pick_up_bowl.json";
  std::vector<int> batches = {1, 2, 4, 8, 16};
  std::vector<int> workers = {1, 2};
  double latency_ms = 50.0;  // 0: no simulated-server rows
  std::string checkpoint;    // a BC checkpoint: rows against that server too
  bool null_policy = true;
  int episodes = 128;  // per row
  int max_steps = 30;  // control steps per episode (the zero policy never succeeds early)
};

struct BatchBenchRow {
  std::string server;  // "simulated_<L>ms", "bc" or "null_in_process"
  int workers = 0, batch = 0, episodes = 0, steps = 0;
  double wall_s = 0, episodes_per_min = 0, control_steps_per_s = 0;
  // The workers' time, summed, in seconds: stepping (physics, rendering, cues), building
  // observations, encoding and sending requests, waiting for and decoding replies.
  double advance_s = 0, observation_s = 0, submit_s = 0, collect_s = 0;
  double worker_cpu_s = 0;  // the workers' CPU time (user + system, their threads included)
  double server_cpu_s = 0;  // the server process's CPU time (user + system) during the row
};

std::vector<BatchBenchRow> BenchBatch(const BatchBenchOptions& options = {});

// control_steps_per_s with `workers` over that with one worker, for `policy`; 0 if either row
// is missing.
double Speedup(const std::vector<ClosedLoopBenchRow>& rows, const std::string& policy, int workers);

}  // namespace axisbench::bench
