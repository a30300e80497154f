#pragma once
// Evaluation sweeps (tasks/sweeps/*.json, documented in tasks/README.md): an object-position
// grid (or, without one, placements drawn from the task's training spawn regions), front-camera
// azimuth offsets, calibration perturbations and repeats, enumerated in a fixed order so that
// episode i means the same thing whatever the worker count or shard layout.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/json.hpp"
#include "axisbench/cue/perturb.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::rollout {

struct GridSpec {
  std::string object;  // the task object that moves; the others stay at their defaults
  Eigen::Vector2d center = Eigen::Vector2d(0.5, 0.0);  // m, world xy
  Eigen::Vector2d extent = Eigen::Vector2d(0.4, 0.6);  // m, full width in x and y
  int nx = 4, ny = 4;
  double jitter = 0.0;  // fraction of a cell the position is jittered by (seeded), 0..1
};

struct SweepSpec {
  std::string name;
  // The position grid; nullopt (no `grid` key): every episode draws the whole placement from the
  // task's training spawn regions, as `demo` does, seeded by the episode's seed.
  std::optional<GridSpec> grid;
  std::vector<double> azimuth_offsets_deg = {0.0};
  std::vector<cue::Perturbation> perturbations = {cue::Perturbation{}};
  int repeats = 1;
  uint64_t seed = 0;
  int max_steps = -1;     // -1: the task's
  int replan_steps = 5;   // actions of a returned chunk executed before asking again
  ObservationConfig observation;
  std::filesystem::path source;
};

// Reads a sweep file; InputError names the file and key path for unknown keys, wrong types,
// out-of-range values.
SweepSpec LoadSweep(const std::filesystem::path& path);
SweepSpec ParseSweep(const core::Json& json, const std::string& source);
core::Json SweepToJson(const SweepSpec& sweep);

// One episode of a sweep.
struct EpisodeSpec {
  int index = 0;
  int azimuth = 0, perturbation = 0, ix = 0, iy = 0, repeat = 0;  // indices into the sweep
  // The moved object's position, m; without a grid the drawn position of the task's first
  // object (its first articulated object if it has no objects).
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  uint64_t seed = 0;        // derives from (sweep seed, index) only
  // xy inside one of the object's training spawn regions (always, without a grid).
  bool in_distribution = false;
};

int EpisodeCount(const SweepSpec& sweep);
// Episode `index` (0 <= index < EpisodeCount): order azimuth, perturbation, iy, ix, repeat (a
// sweep without a grid has one cell, ix = iy = 0).
EpisodeSpec EnumerateEpisode(const task::TaskSpec& task, const SweepSpec& sweep, int index);
// The world placement of an episode. With a grid: every object at its default, the moved one at
// xy. Without: task::SampleInitialPlacement from a generator seeded with the episode's seed (a
// stream apart from the one `demo --seed` draws episode i's placement from).
task::InitialPlacement EpisodePlacement(const task::TaskSpec& task, const SweepSpec& sweep,
                                        const EpisodeSpec& episode);

// "i/N": the shard with every episode whose index % N == i. Throws InputError otherwise.
struct Shard {
  int index = 0, count = 1;
  bool Contains(int episode) const { return episode % count == index; }
};
Shard ParseShard(const std::string& text);

}  // namespace axisbench::rollout
