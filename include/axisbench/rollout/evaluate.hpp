#pragma once
// `axisbench eval`: runs a sweep's episodes against a policy server, appending one JSON line
// per finished episode to DIR/episodes.jsonl (flushed as it ends). A rerun with the same DIR
// keeps the finished episodes, drops those that ended in an error and runs what is missing,
// so an interrupted sweep loses nothing and every episode appears exactly once. The server's
// metadata frame is kept in DIR/policy_metadata.json (binary values described, not copied).

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>
#include <string>

#include "axisbench/core/json.hpp"
#include "axisbench/policy/policy.hpp"
#include "axisbench/rollout/records.hpp"
#include "axisbench/rollout/sweep.hpp"
#include "axisbench/task/stages.hpp"

namespace axisbench::rollout {

struct EvalOptions {
  std::filesystem::path task, sweep, out;
  std::string policy_url;  // ws://HOST:PORT
  int workers = 1;         // processes, each with its own world, EGL context and connection
  // Observations per policy request. Above 1, each worker holds 2 x batch episodes in two
  // groups, each group's queries sent as one {"batch": [...]} request on its own connection,
  // so one group steps while the other's request is at the server; the server must advertise
  // "max_batch" >= batch. Outcomes do not depend on it.
  int batch = 1;
  Shard shard;
  int limit = -1;  // run at most this many of the missing episodes (-1: all)
  double connect_timeout_s = 30.0;
  double request_timeout_s = 30.0;
  // A worker stops after this many policy requests in a row failed every episode they held (a
  // transport failure fails them all; with batch 1, a request is its episode's); a request with
  // any entry answered well resets the count.
  int max_consecutive_errors = 3;
  bool progress = true;            // a live progress line on stderr
  bool privileged = false;         // add privileged/* keys (overrides the sweep's setting)
  enum class Video { kNone, kFailures, kAll };
  Video video = Video::kNone;      // DIR/videos/episode_<index>.mp4: front | wrist | cues
  // Cues sent (names among the sweep's cues, the task's and the built-in presets); nullopt:
  // the sweep's list if it has one, else the task's.
  std::optional<std::vector<std::string>> cues;
  // Each worker writes where its time went to DIR/timing/worker_<pid>.json (benchmarks).
  bool record_timing = false;
  // When set, each worker makes its policy with this (in its own process) instead of
  // connecting to policy_url, which is then not used: benchmarks of the harness alone.
  std::function<std::unique_ptr<policy::Policy>()> in_process_policy;
  // When set (and batch is 1), each episode gets its own policy made with this from the
  // episode's world, task and seed: a privileged in-process policy such as the scripted expert
  // (ExpertPolicy). policy_url is then not used either.
  std::function<std::unique_ptr<policy::Policy>(const sim::World&, const task::TaskSpec&, uint64_t)>
      episode_policy;
  // Run the one worker (workers must be 1) in this process instead of forking it: a policy
  // that lives in a Python interpreter (the axisbench module), which a fork would copy. The
  // progress line is then printed once, at the end.
  bool in_this_process = false;
};

struct EvalSummary {
  int total = 0;          // episodes of this shard
  int already_done = 0;   // found in episodes.jsonl at start
  int ran = 0;            // run now
  int successes = 0;      // over every recorded episode of the shard
  int errors = 0;         // of those run now
  bool stopped = false;   // a worker gave up (consecutive errors, e.g. the server is gone)
  std::string stop_reason;
};

// Called once a run has recorded its episodes (also when a worker gave up, if anything was
// recorded), before RunEvaluation returns or throws, with the run's task: where `eval` writes
// DIR/report.json and the heatmaps (score::WriteReport, a layer above this one).
using RecordedHook = std::function<void(const task::TaskSpec& task)>;

// Runs the evaluation, then calls `on_recorded`. Before it writes anything or starts a worker
// it checks the options (the --policy url's form, timeouts, --out), the task and the sweep,
// and connects to the server once (when there is anything to run), so a wrong command line or
// an unreachable server leaves no run directory behind.
// Throws InputError for bad task, sweep or options (the message names the flag and value);
// Error "cannot reach the policy server at URL (waited --connect-timeout T s; ...): ..." when
// no server answers; Error "eval stopped early: worker K: <its error>; ..." when a worker gave
// up or failed (after recording what it finished and, if anything was recorded, calling
// `on_recorded`).
EvalSummary RunEvaluation(const EvalOptions& options, const RecordedHook& on_recorded);

// ---- The pieces `eval` is made of, shared with `suite run` (suite/suite.hpp). ----

// How one episode starts: everything its outcome depends on besides the task and the policy.
struct EpisodeSetup {
  task::InitialPlacement placement;
  double azimuth_offset_deg = 0.0;   // of the front camera from the task's
  Observer::CameraErrors camera_errors;  // the cues' mis-calibration
  uint64_t seed = 0;                     // the episode's (an in-process expert's draws)
};

// The episodes of one task that a run holds, by index, however they are specified (a sweep
// enumerates them; a suite manifest lists them). Each index's setup and description must be a
// pure function of the index.
struct EpisodePlan {
  const task::TaskSpec* task = nullptr;
  std::string label = "eval";  // the progress line's
  ObservationConfig observation;
  int max_steps = -1;  // -1: the task's
  int replan_steps = 5;
  const task::StageList* stages = nullptr;  // tracked in every episode; null: none
  std::function<EpisodeSetup(int index)> setup;
  // The record's keys that say which episode it is ("index" among them); the outcome's keys
  // (EpisodeOutcome) are added to it.
  std::function<core::Json(int index)> describe;
};

// The sweep's plan (`eval`): episode i is EnumerateEpisode(task, sweep, i). Holds references.
EpisodePlan SweepPlan(const task::TaskSpec& task, const SweepSpec& sweep);

// The options' checks that need nothing else (workers, batch, url form, timeouts, --out).
void ValidateOptions(const EvalOptions& options);
// Connects once, checks the batch size against the server's max_batch and closes; returns the
// keys the server says its policy reads (its metadata's "observation_keys"; nullopt where it
// does not say, or the policy is in process). Throws as RunEvaluation documents, and
// InputError "the policy server at URL: its metadata's "observation_keys": ..." where that
// field is not a list of strings.
std::optional<std::vector<std::string>> ProbePolicyServer(const EvalOptions& options);

// `observation` with its keys narrowed to `keys` (ObservationConfig::keys; nullopt: returned
// as it is), for episodes of `task`. Throws InputError "the policy server at URL reads "KEY"
// (its metadata's observation_keys), which WHAT does not send; it sends: ..." for the first
// key that is not among ObservationKeys (`what` names the run: "this run", "suite task T").
ObservationConfig NarrowObservation(ObservationConfig observation, const task::TaskSpec& task,
                                    const std::optional<std::vector<std::string>>& keys,
                                    const std::string& url, const std::string& what);

// Held while a run writes into a directory (created if missing): an flock on DIR/.lock,
// which names the holder's pid. The kernel releases it when the process dies, so a killed
// run never blocks its own resume. A second run into the same directory gets InputError
// "--out DIR: another run is writing there (pid P); ...".
class RunLock {
 public:
  explicit RunLock(const std::filesystem::path& dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

struct PlanOutcome {
  bool stopped = false;  // a worker gave up or failed
  std::string reason;
};
// Runs `todo` (indices of `plan`) in options.workers processes, each appending a record per
// finished episode to options.out/episodes.jsonl, with a progress line that counts from
// `already_done` of `total`.
PlanOutcome RunPlan(const EvalOptions& options, const EpisodePlan& plan,
                    const std::vector<int>& todo, int already_done, int total);

}  // namespace axisbench::rollout
