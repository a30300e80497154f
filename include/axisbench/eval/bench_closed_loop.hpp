#pragma once
// Closed-loop throughput: control steps per second of full episodes (render both views and
// cues, encode, query the policy, decode, step the physics), by policy and worker count. Two
// policies: the Python reference server (scripts/serve_policy.py --policy zero, over the
// websocket) and an in-process null policy (policy::NullPolicy: encodes, answers zeros, no
// socket), so that the harness's own scaling is told apart from the server's cost.

#include <string>
#include <vector>

namespace axisbench::eval {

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

// control_steps_per_s with `workers` over that with one worker, for `policy`; 0 if either row
// is missing.
double Speedup(const std::vector<ClosedLoopBenchRow>& rows, const std::string& policy, int workers);

}  // namespace axisbench::eval
