#include "expert_episode.hpp"

#include "axisbench/task/success.hpp"

namespace axisbench::task {

ExpertEpisode RunExpertEpisode(const TaskSpec& task, sim::World& world, uint64_t seed,
                               const ExpertEpisodeOptions& options) {
  ExpertEpisode ep;
  Expert expert(task, seed);
  SuccessTracker tracker(task);
  int after_done = 0;
  for (int t = 0; t < task.max_steps; ++t) {
    if (options.record_states) ep.states.push_back(world.GetState());
    const sim::Action a = expert.Act(world);
    world.Step(a);
    ep.actions.push_back(a);
    tracker.Update(world);
    if (tracker.success() && options.stop_at_success) break;
    if (expert.done() && ++after_done > options.steps_after_done) break;
  }
  ep.success = tracker.success();
  ep.success_step = tracker.success_step();
  ep.expert_failed = expert.failed();
  ep.log = expert.log();
  return ep;
}

}  // namespace axisbench::task
