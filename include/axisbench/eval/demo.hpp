#pragma once
// Demonstrations: the scripted expert run through the policy path, recorded with both views,
// both cues, proprioception and camera matrices into an HDF5 file (io::DemoWriter); and their
// replay from the stored initial state.

#include <filesystem>
#include <string>

namespace axisbench::eval {

struct DemoOptions {
  std::filesystem::path task, out;
  int episodes = 10;
  uint64_t seed = 0;
  int workers = 1;           // processes; demos are merged in episode order
  bool keep_failed = false;  // also store episodes the expert failed
  bool progress = true;      // live progress line on stderr
};

struct DemoSummary {
  int attempted = 0, kept = 0, failed = 0;
  double wall_s = 0.0;
  double demos_per_min() const { return wall_s > 0 ? 60.0 * attempted / wall_s : 0.0; }
};

// Episode i's placement and expert seed derive from (seed, i) only, so the file does not
// depend on the worker count. The file appears under `out` only when complete.
DemoSummary GenerateDemos(const DemoOptions& options);

struct ReplayResult {
  int steps = 0;
  double max_state_error = 0.0;  // largest |stored - replayed| over every state entry
  bool stored_success = false, replayed_success = false;
  bool reproduced(double tolerance = 1e-9) const {
    return max_state_error <= tolerance && stored_success == replayed_success;
  }
};

// Replays demo_<k> of `file`: rebuilds the episode's world (its placement recomputed from the
// run seed in env_args, the episode identified by the demo's expert seed; articulated bases
// stand where they stood), restores its first state, executes the stored actions and compares
// each state before an action with the stored one. Throws InputError if no episode matches.
ReplayResult ReplayDemo(const std::filesystem::path& file, int k);

}  // namespace axisbench::eval
