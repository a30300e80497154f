#pragma once
// One closed-loop episode: observe, ask the policy, execute its actions through the world's
// action interface, check success. An Episode is that loop as a value a worker advances step by
// step, so one worker can hold several at once and ask a policy for all of them in one batch;
// RunEpisode drives one to its end with one policy call per query. And the in-process expert
// policy.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "axisbench/policy/policy.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/expert.hpp"
#include "axisbench/task/stages.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::rollout {

// 64-bit FNV-1a of `bytes`, continuing from `h`: the executed actions' hash
// (EpisodeStats::actions_hash) and a suite manifest line's seed.
inline constexpr uint64_t kFnv1aOffset = 14695981039346656037ull;
uint64_t Fnv1a(std::string_view bytes, uint64_t h = kFnv1aOffset);
// `h` as 16 lower-case hex digits, as records and manifests write hashes.
std::string HashHex(uint64_t h);

struct EpisodeOptions {
  int max_steps = -1;           // control steps; -1: the task's max_steps
  int replan_steps = 0;         // actions of a chunk executed before asking again; 0: all
  bool stop_at_success = true;  // end at the first step the success predicate holds
  bool render = true;           // false: frames carry no images (policies that need none)
  bool build_observation = true;  // false: the policy gets an empty map (in-process expert)
  int64_t episode_id = -1;  // sent as the observation's episode key; -1: not sent
  // The task's stages to track (task/stages.hpp; must outlive the episode); null: none.
  const task::StageList* stages = nullptr;
};

// One stage's outcome in a finished episode, with its name.
struct StageRecord {
  std::string name;
  task::StageOutcome outcome;
};

struct EpisodeStats {
  bool success = false;   // success once: the task's condition held for its hold_steps at some
                          // step (latched; with stop_at_success the episode ends there)
  bool success_at_end = false;  // the condition held after the last executed step
  int steps = 0;          // control steps executed
  int success_step = -1;  // steps executed when success was first reported, -1 if never
  std::string error;      // non-empty if the episode ended by an error (policy, action)
  int queries = 0;        // policy calls
  std::vector<double> latency_ms;  // per policy call, wall clock
  double wall_s = 0.0;
  uint64_t actions_hash = 0;  // FNV-1a of the executed actions' float64 bytes, in order
  std::vector<StageRecord> stages;  // with EpisodeOptions::stages: one per stage, in order
  int furthest_stage = -1;          // index into stages of the highest reached; -1 none
};

// Called before each executed action with the world as the policy saw it and the frame.
using StepCallback =
    std::function<void(const sim::World& world, const Frame& frame, const sim::Action& action)>;

// One episode in progress. Advance() executes queued actions, one control step each, until the
// episode needs the policy (kNeedsQuery: observation() is what to send) or has ended; Deliver()
// or Fail() then answers the query. The sequence of states, and so the outcome, depends on the
// world, the observer's episode settings and the answers only: not on when they arrive or
// what else the caller does in between (other episodes need their own world and observer).
class Episode {
 public:
  enum class Phase { kNeedsQuery, kHasActions, kEnded };

  // From the world's current state (the caller placed it and called observer.SetEpisode; both
  // must outlive the episode). `on_step` runs before each executed action.
  Episode(sim::World& world, Observer& observer, const task::TaskSpec& task,
          const EpisodeOptions& options = {}, StepCallback on_step = {});
  ~Episode();
  Episode(Episode&&) noexcept;
  Episode& operator=(Episode&&) noexcept;

  // Runs until the episode needs a query or ends (a no-op in either of those phases).
  void Advance();
  Phase phase() const { return phase_; }
  bool ended() const { return phase_ == Phase::kEnded; }

  // In kNeedsQuery: the observation for the policy (empty when the options build none).
  policy::Observation TakeObservation();
  // In kNeedsQuery: the policy's answer, taken `latency_ms` from asking; its actions are
  // checked here (non-finite ones end the episode with the error, as Fail does).
  void Deliver(const policy::ActionChunk& chunk, double latency_ms);
  // In kNeedsQuery: the query failed; the episode ends with `error`.
  void Fail(std::string error);

  const EpisodeStats& stats() const { return stats_; }
  // The highest stage reached so far (-1: none, or no stages tracked), and its name ("").
  int furthest_stage() const;
  std::string furthest_stage_name() const;

 private:
  void End();
  struct State;
  std::unique_ptr<State> s_;
  Phase phase_ = Phase::kHasActions;
  EpisodeStats stats_;
};

// Runs one episode from the world's current state (the caller resets and places it, and calls
// observer.SetEpisode). A policy failure (server error, timeout, malformed or non-finite
// actions) ends the episode with `error` set; it is not thrown.
EpisodeStats RunEpisode(sim::World& world, Observer& observer, policy::Policy& policy,
                        const task::TaskSpec& task, const EpisodeOptions& options = {},
                        const StepCallback& on_step = {});

// The scripted expert as a policy: reads the privileged state of `world` (which must outlive
// it) and answers one action per call; the observation is ignored.
class ExpertPolicy : public policy::Policy {
 public:
  ExpertPolicy(const task::TaskSpec& task, const sim::World& world, uint64_t seed);
  policy::ActionChunk Act(const policy::Observation& observation) override;
  void Reset() override;
  const policy::Map& metadata() const override { return metadata_; }
  const task::Expert& expert() const { return *expert_; }
  bool needs_observation() const { return false; }

 private:
  const task::TaskSpec* task_;
  const sim::World* world_;
  uint64_t seed_;
  std::unique_ptr<task::Expert> expert_;
  policy::Map metadata_;
};

}  // namespace axisbench::rollout
