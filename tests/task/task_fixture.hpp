#pragma once
// Shared helpers of the task tests: where the shipped tasks are, and one seeded episode.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "expert_episode.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/expert.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task::testing {

inline std::filesystem::path TasksDir() {
  return std::filesystem::path(AXISBENCH_TEST_DATA_DIR).parent_path() / "tasks";
}

inline TaskSpec Shipped(const std::string& name) { return LoadTask(TasksDir() / (name + ".json")); }

// The tasks issues 4 and 9 ask for; every one must ship.
inline const std::vector<std::string>& ShippedTaskNames() {
  static const std::vector<std::string> names = {
      "pick_up_bowl", "pick_up_bowl_lift", "pick_place_bowl", "pick_place_grape", "pick_up_pear",
      "open_drawer",  "turn_on_stove",     "close_pot",       "put_both",         "stove_moka", "flip_pot"};
  return names;
}

// The tasks issue 9 adds.
inline const std::vector<std::string>& NewTaskNames() {
  static const std::vector<std::string> names = {"turn_on_stove", "close_pot", "put_both",
                                                 "stove_moka",    "flip_pot"};
  return names;
}

// Episode `index` of a run seeded `seed`: the placement from the episode's generator, then the
// expert's seed from the same generator.
struct SeededEpisode {
  InitialPlacement placement;
  ExpertEpisode episode;
};

inline SeededEpisode RunSeeded(const TaskSpec& task, uint64_t seed, uint64_t index,
                               const ExpertEpisodeOptions& options = {}) {
  core::Rng rng = core::Rng::ForEpisode(seed, index);
  SeededEpisode out;
  out.placement = SampleInitialPlacement(task, rng);
  sim::World world(MakeWorldSpec(task), SimPlacement(task, out.placement));
  out.episode = RunExpertEpisode(task, world, rng.NextU64(), options);
  return out;
}

}  // namespace axisbench::task::testing
