#include "axisbench/eval/episode.hpp"

#include <chrono>
#include <deque>

#include "axisbench/core/error.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::eval {

namespace {
using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
}  // namespace

EpisodeStats RunEpisode(sim::World& world, Observer& observer, policy::Policy& policy,
                        const task::TaskSpec& task, const EpisodeOptions& options,
                        const StepCallback& on_step) {
  const auto t0 = Clock::now();
  EpisodeStats stats;
  task::SuccessTracker tracker(task);
  const int max_steps = options.max_steps >= 0 ? options.max_steps : task.max_steps;
  std::deque<policy::Action> queue;
  policy.Reset();
  while (stats.steps < max_steps) {
    const Frame& frame = observer.Observe(world, options.render);
    if (queue.empty()) {
      const auto tq = Clock::now();
      try {
        const policy::ActionChunk chunk =
            policy.Act(options.render && options.build_observation
                           ? observer.ToPolicyObservation(frame, world)
                           : policy::Observation{});
        policy::ValidateActions(chunk);
        const size_t n = options.replan_steps > 0
                             ? std::min<size_t>(options.replan_steps, chunk.actions.size())
                             : chunk.actions.size();
        queue.assign(chunk.actions.begin(), chunk.actions.begin() + static_cast<long>(n));
      } catch (const Error& e) {
        // The one place a policy failure is caught: it becomes the episode's error record.
        stats.error = e.what();
        break;
      }
      stats.latency_ms.push_back(MsSince(tq));
      ++stats.queries;
    }
    const policy::Action& next = queue.front();
    const sim::Action a = Eigen::Map<const sim::Action>(next.data());
    if (on_step) on_step(world, frame, a);
    queue.pop_front();
    world.Step(a);
    ++stats.steps;
    if (tracker.Update(world) && stats.success_step < 0) {
      stats.success = true;
      stats.success_step = stats.steps;
      if (options.stop_at_success) break;
    }
  }
  stats.wall_s = MsSince(t0) / 1000.0;
  return stats;
}

ExpertPolicy::ExpertPolicy(const task::TaskSpec& task, const sim::World& world, uint64_t seed)
    : task_(&task), world_(&world), seed_(seed) {
  metadata_["policy"] = "expert";
  Reset();
}

void ExpertPolicy::Reset() { expert_ = std::make_unique<task::Expert>(*task_, seed_); }

policy::ActionChunk ExpertPolicy::Act(const policy::Observation&) {
  const sim::Action a = expert_->Act(*world_);
  policy::ActionChunk chunk;
  policy::Action out;
  // Rounded to float32, as a served policy's actions arrive and as demonstrations store them,
  // so a replay of the stored actions executes exactly what was executed.
  for (int k = 0; k < policy::kActionDim; ++k) out[k] = static_cast<float>(a[k]);
  chunk.actions.push_back(out);
  return chunk;
}

}  // namespace axisbench::eval
