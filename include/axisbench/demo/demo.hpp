#pragma once
// Demonstrations: the scripted expert run through the policy path, recorded with both views,
// their cues, proprioception and camera matrices into an HDF5 file (io::DemoWriter); their
// replay from the stored initial state; and cues added to a recorded file afterwards.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::task {
struct TaskSpec;
}

namespace axisbench::demo {

struct DemoOptions {
  std::filesystem::path task, out;
  int episodes = 10;
  uint64_t seed = 0;
  int workers = 1;           // processes; demos are merged in episode order
  bool keep_failed = false;  // also store episodes the expert failed
  bool progress = true;      // live progress line on stderr
  // Front-camera azimuth offsets (degrees, like a sweep's azimuth_offsets_deg): episode i is
  // recorded from azimuths_deg[i % size], so the viewpoint depends on i only.
  std::vector<double> azimuths_deg = {0.0};
  // Cues recorded (names among the task's cues and the built-in presets); nullopt: the task's.
  std::optional<std::vector<std::string>> cues;
};

struct DemoSummary {
  int attempted = 0, kept = 0, failed = 0;
  double wall_s = 0.0;
  double demos_per_min() const { return wall_s > 0 ? 60.0 * attempted / wall_s : 0.0; }
  // The facts of a demo run as `axisbench demo --facts` writes them: {"episodes": attempted,
  // "kept", "failed", "expert": the expert's success over every episode run, kept or not, as
  // score::RateJson (k/n with its 95% Wilson interval), "demos_per_min", "wall_s"}.
  core::Json ToJson() const;
};

// Episode i's placement and expert seed derive from (seed, i) only, so the file does not
// depend on the worker count. The file appears under `out` only when complete.
DemoSummary GenerateDemos(const DemoOptions& options);

// One worker's share of GenerateDemos, run in this process (GenerateDemos forks the workers
// that run it): episodes k, k + n, k + 2n, ... of `options` (of `task`, loaded from
// options.task) into the demo file `path`, a line "index kept success" per episode appended to
// `log`. The task's world model (URDFs, meshes) is built once, for all of its episodes.
void RecordDemoPart(const DemoOptions& options, const task::TaskSpec& task, int k, int n,
                    const std::filesystem::path& path, const std::filesystem::path& log);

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

// The HDF5 names of the two views (obs/<view>_rgb, obs/<view>_<cue>).
inline constexpr const char* kFrontDatasetView = "agentview";
inline constexpr const char* kWristDatasetView = "eye_in_hand";

struct AddCuesOptions {
  std::filesystem::path demos, out;
  std::vector<std::string> cues;  // names among the file's task's cues and the presets
};

struct AddCuesSummary {
  int demos = 0, frames = 0;
};

// Writes a copy of `demos` to `out` with obs/<view>_<name> of every listed cue added (or
// replaced): each stored state is restored, the views rendered and the cues computed as
// recording does (a pure function of the state, the demo's azimuth_offset_deg and the TCP
// positions of the earlier states). data's `cues` attribute lists every cue the copy holds.
// The copy is written to `<out>.partial` and renamed when complete; `demos` is only read.
// Throws InputError if out names the input, a cue is unknown, or the file's states do not fit
// this build's world.
AddCuesSummary AddCuesToDemos(const AddCuesOptions& options);

}  // namespace axisbench::demo
