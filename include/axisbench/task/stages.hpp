#pragma once
// Task stages: where an episode got to, not only whether it succeeded. A task's stages are an
// ordered list of named predicates of the predicate table (predicate.hpp), the last of them the
// task's own success; for pick and place, say: reach -> grasp -> lift -> over the plate -> placed.
//
// Stages are derived metrics of an episode, not part of the task: they live beside the task
// files, in `<task dir>/stages/<task file stem>.json`, so a frozen suite's identity (a hash of
// its task files) does not move when a stage is added or retuned; a run records the stage
// file's hash on its own. A task without a stage file has one stage, its success.
//
// JSON: {"stages": [{"name": "reach", "predicate": {"type": "tcp_near", ...}}, ...,
//                   {"name": "placed", "predicate": "success"}]}
// A predicate object is one of the table's (no hold_steps: a stage holds at the first control
// step its condition does); the string "success" is the task's success predicate, with its
// hold_steps, and must be the last stage and only there.
//
// The rules an episode's stages are scored by (StageTracker):
// - stage k is reached at the first control step t at which its condition holds and stage
//   k - 1 has been reached (at t or before) or held at reset; the success stage is reached at
//   the step the task's SuccessTracker reports success, whatever came before;
// - a stage whose condition already holds at reset (before any action) is recorded as such and
//   not credited until its condition has been false at some step after reset and holds again
//   (BEHAVIOR-1K's rule: nothing is credited for what the scene gave);
// - the furthest stage is the highest stage reached (-1 for none).

#include <filesystem>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/predicate.hpp"
#include "axisbench/task/success.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::task {

struct Stage {
  std::string name;
  bool is_success = false;  // the task's success predicate (the last stage)
  SuccessSpec predicate;    // unused where is_success
};

struct StageList {
  std::filesystem::path source;  // the stage file (empty: the default list of a task without one)
  std::vector<Stage> stages;     // at least one; the last is_success

  std::vector<std::string> Names() const;
};

// `<dir of task.source>/stages/<stem of task.source>.json` (empty path for a task built in code).
std::filesystem::path StageFilePath(const TaskSpec& task);

// Reads and checks a stage file against `task`. Throws InputError naming the file and the stage
// (its index and name) for: a bad file, an empty list, a stage without a name or with a name
// used twice, a predicate of an unknown type or naming an unknown object, articulated object,
// joint or link, hold_steps on a stage, "success" anywhere but last, a last stage that is not
// "success".
StageList ReadStages(const std::filesystem::path& file, const TaskSpec& task);

// The task's stage list: ReadStages(StageFilePath(task)) if that file exists, else one stage
// named "success".
StageList LoadStages(const TaskSpec& task);

// One stage's outcome in an episode.
struct StageOutcome {
  int first_step = -1;    // the control step it was reached at (StageTracker's rules); -1 never
  bool at_reset = false;  // its condition held at reset (before any action)
  bool at_end = false;    // its condition held after the last control step
};

// An episode's stages, step by step. Usage: Begin(world) after reset, Update(world, tracker)
// after each control step (after tracker.Update), Finish(world, tracker) once at the end.
class StageTracker {
 public:
  // `task` and `stages` must outlive the tracker.
  StageTracker(const TaskSpec& task, const StageList& stages);

  void Begin(const sim::World& world);
  void Update(const sim::World& world, const SuccessTracker& success);
  void Finish(const sim::World& world, const SuccessTracker& success);

  const std::vector<StageOutcome>& outcomes() const { return outcomes_; }
  int furthest() const;  // index of the highest stage reached; -1 if none
  const StageList& stages() const { return *stages_; }

  // {"stages": [{"name": s, "first_step": t|null, "at_reset": b, "at_end": b}, ...] (in order),
  //  "furthest_stage": name|null, "furthest_stage_index": k (-1 for none)}
  core::Json ToJson() const;

 private:
  const TaskSpec* task_;
  const StageList* stages_;
  std::vector<StageOutcome> outcomes_;
  std::vector<bool> armed_;  // may be credited: false for a stage held at reset until its
                             // condition has been seen false since
  int steps_ = 0;
};

}  // namespace axisbench::task
