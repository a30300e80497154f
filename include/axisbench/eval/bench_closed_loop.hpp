#pragma once
// Closed-loop throughput: control steps per second of full episodes (render both views and
// cues, encode, query the zero server, decode, step the physics), by worker count.

#include <string>
#include <vector>

namespace axisbench::eval {

struct ClosedLoopBenchOptions {
  std::string task = "tasks/pick_up_bowl.json";
  std::vector<int> workers = {1, 2};
  int episodes = 8;    // per worker count (at least one per worker)
  int max_steps = 50;  // control steps per episode
};

struct ClosedLoopBenchRow {
  int workers = 0;
  double control_steps_per_s = 0.0;             // all workers together
  double control_steps_per_s_per_worker = 0.0;
  int steps = 0;
  double wall_s = 0.0;
};

// Starts scripts/serve_policy.py --policy zero and runs `episodes` episodes per row.
std::vector<ClosedLoopBenchRow> BenchClosedLoop(const ClosedLoopBenchOptions& options = {});

}  // namespace axisbench::eval
