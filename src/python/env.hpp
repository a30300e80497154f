#pragma once
// One in-process episode environment (the Python module's axisbench.make): the evaluator's own
// closed loop (rollout::Episode) driven one action per step, so an episode stepped from Python
// executes, observes and ends exactly as `axisbench eval` and `axisbench demo` run it. Plain
// C++ (no Python type): env_bind.cpp wraps it. Private to src/python.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "axisbench/core/json.hpp"
#include "axisbench/policy/policy.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/task/stages.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::python {

struct EnvConfig {
  std::string task;  // a task name (tasks/<name>.json) or a task file
  bool front = true, wrist = true;  // views rendered and sent
  // Cues: each entry a name (the task's cues, then the presets) or a cue object as a task's
  // cue list holds it, as JSON text; nullopt: the task's.
  std::optional<std::vector<std::string>> cues;
  int width = 0, height = 0;  // both views' image size; 0: the task's
  bool privileged = false;    // privileged/<object>_pos and _quat
  bool cameras = true;        // <view>_intrinsics / _extrinsics
  // The keys observations carry (among ObservationKeys); nullopt: all.
  std::optional<std::vector<std::string>> observation_keys;
  int max_steps = -1;  // -1: the task's
  bool stop_at_success = true;
};

// What one reset starts from: the options Python passes as a JSON object.
//   {"index": i}  with reset's seed: the placement `axisbench demo --seed SEED` gives episode i
//   {"episode": <suite manifest line>}  placement, azimuth, calibration error, max_steps
//   {"placement": {"objects": [{"name", "xy": [x, y], "yaw"}], "articulated": [...]}}
//   {"azimuth_offset_deg": a}
//   {"calibration": {"rotation_deg", "translation_cm", "focal_pct", "principal_px"}}
//      (errors drawn from the seed, as a sweep's perturbation level)
struct StepResult {
  policy::Map observation;
  double reward = 0.0;
  bool terminated = false, truncated = false;
};

class SimEnv {
 public:
  // Loads the task and builds its world model and renderer (an EGL context of its own, current
  // on the calling thread). Throws InputError for an unknown task, cue or observation key.
  explicit SimEnv(const EnvConfig& config);
  ~SimEnv();
  SimEnv(const SimEnv&) = delete;
  SimEnv& operator=(const SimEnv&) = delete;

  // Starts an episode; returns its first observation. `options_json` as above ("{}": none).
  // Throws InputError naming an unknown option or a bad value.
  policy::Map Reset(uint64_t seed, const std::string& options_json);
  // Executes one action (finite; checked by the caller) and returns what followed. Throws
  // InputError before reset, after the episode ended, or for a non-finite action.
  StepResult Step(const policy::Action& action);

  bool started() const { return episode_.has_value(); }
  bool ended() const { return episode_ && episode_->ended(); }
  const rollout::EpisodeStats& stats() const;
  int furthest_stage() const;
  const task::TaskSpec& task() const { return task_; }
  const task::StageList& stages() const { return stages_; }
  int max_steps() const { return max_steps_; }
  const rollout::ObservationConfig& observation_config() const;
  std::vector<std::string> ObservationKeys() const;  // what observations carry, in order
  // The world's full state (sim::World::GetState) and the current frame's inputs to a view's
  // cues: "front" or "wrist" (camera as the cues used it, TCP pose, gripper, depth, history).
  std::vector<double> State() const;
  struct CueView {
    core::Camera camera;
    core::Pose X_W_tcp;
    double gripper_opening = 1.0;
    core::Image rgb;
    std::vector<float> depth;
    std::vector<Eigen::Vector3d> tcp_history;
  };
  CueView CueInputsOf(const std::string& view) const;
  // RGB of the true front camera at the current state.
  core::Image RenderFront();

 private:
  void Observe();  // the frame of the current state, once the episode has ended
  // The observation of the ended episode's last state (as TakeObservation would make it).
  policy::Map FinalObservation() const;

  EnvConfig config_;
  task::TaskSpec task_;
  task::StageList stages_;
  std::shared_ptr<const sim::WorldModel> model_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<rollout::Observer> observer_;
  std::optional<rollout::Episode> episode_;
  int max_steps_ = 0;
  int episode_max_steps_ = 0;  // this episode's (a manifest line may set it)
  int64_t episode_id_ = 0;
  bool final_observed_ = false;  // the ended episode's last state has been observed
};

}  // namespace axisbench::python
