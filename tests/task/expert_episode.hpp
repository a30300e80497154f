#pragma once
// A test driver of the scripted expert alone: no observer, no policy interface, the raw
// (unrounded) actions, and a few steps after the expert is done for objects to settle. The
// harness's one episode loop is eval::Episode; the task layer's tests cannot use it (it sits
// above them) and need what it does not record (every state, the expert's log).

#include <cstdint>
#include <string>
#include <vector>

#include "axisbench/sim/world.hpp"
#include "axisbench/task/expert.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task {

struct ExpertEpisodeOptions {
  bool stop_at_success = true;  // end at the first step the SuccessTracker reports success
  int steps_after_done = 10;    // steps run after the expert is done (objects settle)
  bool record_states = true;    // fill ExpertEpisode::states
};

struct ExpertEpisode {
  std::vector<sim::Action> actions;         // one per control step
  std::vector<std::vector<double>> states;  // states[t] = World::GetState() before actions[t]
  bool success = false;
  int success_step = -1;  // index of the step after which success was first reported
  bool expert_failed = false;
  std::vector<std::string> log;  // the expert's phase log
};

// Runs the expert on `world` from its current state until success (with stop_at_success),
// steps_after_done steps after the expert is done, or task.max_steps steps.
ExpertEpisode RunExpertEpisode(const TaskSpec& task, sim::World& world, uint64_t seed,
                               const ExpertEpisodeOptions& options = {});

}  // namespace axisbench::task
