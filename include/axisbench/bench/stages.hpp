#pragma once
// `axisbench bench stages`: what tracking a task's stages costs per control step, against the
// control step itself (World::Step: IK and the physics substeps; no rendering, so the fraction
// is an upper bound of the share in an evaluated step). The scripted expert drives each episode
// (it reaches every stage, so every predicate is evaluated on states where it matters).

#include <filesystem>
#include <string>
#include <vector>

namespace axisbench::bench {

struct StageBenchOptions {
  std::vector<std::filesystem::path> tasks;  // empty: every task with a stage file in tasks/
  int repeats = 3;                           // episodes per task (the median is reported)
  unsigned long long seed = 0;               // placement and expert seed of episode i: (seed, i)
};

struct StageBenchRow {
  std::string task;
  int stages = 0;
  int steps = 0;               // control steps of the median episode
  double step_us = 0.0;        // World::Step per control step, median over episodes
  double stage_us = 0.0;       // StageTracker::Update per control step, median over episodes
  double fraction = 0.0;       // stage_us / step_us
};

// Throws InputError for a task file that cannot be read.
std::vector<StageBenchRow> BenchStages(const StageBenchOptions& options);

}  // namespace axisbench::bench
