#include "axisbench/rollout/episode.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <optional>

#include "axisbench/core/error.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::rollout {

namespace {
using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

uint64_t HashDouble(uint64_t h, double x) {
  char bytes[sizeof x];
  std::memcpy(bytes, &x, sizeof x);
  return Fnv1a(std::string_view(bytes, sizeof x), h);
}
}  // namespace

uint64_t Fnv1a(std::string_view bytes, uint64_t h) {
  for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

std::string HashHex(uint64_t h) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

struct Episode::State {
  sim::World* world;
  Observer* observer;
  EpisodeOptions options;
  StepCallback on_step;
  task::SuccessTracker tracker;
  std::optional<task::StageTracker> stages;  // with options.stages
  int max_steps;
  std::deque<policy::Action> queue;
  const Frame* frame = nullptr;  // this step's observation, until its action is executed
  Clock::time_point t0 = Clock::now();
};

Episode::Episode(sim::World& world, Observer& observer, const task::TaskSpec& task,
                 const EpisodeOptions& options, StepCallback on_step)
    : s_(std::make_unique<State>(State{
          .world = &world,
          .observer = &observer,
          .options = options,
          .on_step = std::move(on_step),
          .tracker = task::SuccessTracker(task),
          .max_steps = options.max_steps >= 0 ? options.max_steps : task.max_steps,
          .queue = {}})) {
  stats_.actions_hash = kFnv1aOffset;
  if (options.stages != nullptr) {
    s_->stages.emplace(task, *options.stages);
    s_->stages->Begin(world);
  }
}

Episode::~Episode() = default;
Episode::Episode(Episode&&) noexcept = default;
Episode& Episode::operator=(Episode&&) noexcept = default;

void Episode::Advance() {
  if (phase_ != Phase::kHasActions) return;
  State& s = *s_;
  while (true) {
    if (stats_.steps >= s.max_steps) return End();
    // Observed every step, queried or not: the step callback records each step's frame.
    if (!s.frame) s.frame = &s.observer->Observe(*s.world, s.options.render);
    if (s.queue.empty()) {
      phase_ = Phase::kNeedsQuery;
      return;
    }
    const policy::Action& next = s.queue.front();
    const sim::Action a = Eigen::Map<const sim::Action>(next.data());
    if (s.on_step) s.on_step(*s.world, *s.frame, a);
    for (double x : next) stats_.actions_hash = HashDouble(stats_.actions_hash, x);
    s.queue.pop_front();
    s.world->Step(a);
    s.frame = nullptr;
    ++stats_.steps;
    const bool success = s.tracker.Update(*s.world);
    if (s.stages) s.stages->Update(*s.world, s.tracker);
    if (success && stats_.success_step < 0) {
      stats_.success = true;
      stats_.success_step = stats_.steps;
      if (s.options.stop_at_success) return End();
    }
  }
}

policy::Observation Episode::TakeObservation() {
  AXB_CHECK(phase_ == Phase::kNeedsQuery, "Episode::TakeObservation outside a query");
  const State& s = *s_;
  if (!s.options.render || !s.options.build_observation) return {};
  policy::Observation obs = s.observer->ToPolicyObservation(*s.frame, *s.world);
  const ObservationConfig& keys = s.observer->config();
  if (s.observer->Sends(keys.step_key)) obs[keys.step_key] = stats_.steps;
  if (s.options.episode_id >= 0 && s.observer->Sends(keys.episode_key)) {
    obs[keys.episode_key] = s.options.episode_id;
  }
  return obs;
}

void Episode::Deliver(const policy::ActionChunk& chunk, double latency_ms) {
  AXB_CHECK(phase_ == Phase::kNeedsQuery, "Episode::Deliver outside a query");
  try {
    policy::ValidateActions(chunk);
    if (chunk.actions.empty()) throw Error("policy reply: no actions");
  } catch (const Error& e) {
    return Fail(e.what());
  }
  State& s = *s_;
  const size_t n = s.options.replan_steps > 0
                       ? std::min<size_t>(s.options.replan_steps, chunk.actions.size())
                       : chunk.actions.size();
  s.queue.assign(chunk.actions.begin(), chunk.actions.begin() + static_cast<long>(n));
  stats_.latency_ms.push_back(latency_ms);
  ++stats_.queries;
  phase_ = Phase::kHasActions;
}

void Episode::Fail(std::string error) {
  AXB_CHECK(phase_ == Phase::kNeedsQuery, "Episode::Fail outside a query");
  // A policy failure is the episode's error record, never an exception.
  stats_.error = std::move(error);
  End();
}

void Episode::End() {
  State& s = *s_;
  stats_.success_at_end = s.tracker.consecutive() > 0;
  if (s.stages) {
    s.stages->Finish(*s.world, s.tracker);
    const auto& names = s.stages->stages().stages;
    stats_.stages.clear();
    for (size_t k = 0; k < names.size(); ++k) {
      stats_.stages.push_back({names[k].name, s.stages->outcomes()[k]});
    }
    stats_.furthest_stage = s.stages->furthest();
  }
  stats_.wall_s = MsSince(s.t0) / 1000.0;
  phase_ = Phase::kEnded;
}

int Episode::furthest_stage() const { return s_->stages ? s_->stages->furthest() : -1; }

std::string Episode::furthest_stage_name() const {
  const int k = furthest_stage();
  return k < 0 ? "" : s_->stages->stages().stages[k].name;
}

EpisodeStats RunEpisode(sim::World& world, Observer& observer, policy::Policy& policy,
                        const task::TaskSpec& task, const EpisodeOptions& options,
                        const StepCallback& on_step) {
  policy.Reset();
  Episode episode(world, observer, task, options, on_step);
  for (episode.Advance(); !episode.ended(); episode.Advance()) {
    const auto tq = Clock::now();
    policy::ActionChunk chunk;
    try {
      chunk = policy.Act(episode.TakeObservation());
    } catch (const Error& e) {
      episode.Fail(e.what());
      continue;
    }
    episode.Deliver(chunk, MsSince(tq));
  }
  return episode.stats();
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

}  // namespace axisbench::rollout
