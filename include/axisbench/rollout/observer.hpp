#pragma once
// What a policy sees at one control step: the task's front and wrist views rendered from the
// world, each view's cues (cue_spec.hpp; computed from the camera with the episode's
// calibration error), proprioception and the cameras' K and T_cw; and the msgpack observation
// built from it (DESIGN.md). Depth is rendered only when a cue needs it.

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/core/visual.hpp"
#include "axisbench/cue/cue.hpp"
#include "axisbench/cue/perturb.hpp"
#include "axisbench/policy/value.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::render {
class Renderer;
struct RendererOptions;
struct RenderOutput;
}

namespace axisbench::rollout {

// Which entries an observation carries and under which keys (defaults: openpi's LIBERO keys).
struct ObservationConfig {
  bool front = true;
  bool wrist = true;
  bool cues = true;        // compute and send the cues (false: none)
  bool cameras = true;     // <view>_intrinsics / <view>_extrinsics
  bool privileged = false;  // privileged/<object>_pos and _quat (for oracle servers)
  std::string image_key = "observation/image";
  std::string wrist_image_key = "observation/wrist_image";
  std::string state_key = "observation/state";
  std::string joint_key = "observation/joint_position";
  // Sent by the episode runner with each query: control steps executed so far in the episode
  // (0: a new episode) and the episode's index in its sweep, so a policy with memory (Diffusion
  // Policy's observation history) keeps one per episode however requests are batched.
  std::string step_key = "observation/step";
  std::string episode_key = "observation/episode";
  // The cues, each sent as <image key>_<name> (e.g. observation/image_axis_cue, uint8 H x W x 3;
  // observation/image_plucker, float32 H x W x 6); nullopt: the task's list.
  std::optional<std::vector<cue::CueSpec>> cue_list;
  // The keys the policy reads (its server's metadata "observation_keys"), among those the flags
  // above send (ObservationKeys): only these are computed and sent. A view is rendered only
  // where its RGB, or a cue drawn from its image or depth, is read; a cue is computed only on
  // the views whose key for it is read. nullopt: every key. Not a sweep file's field: the
  // evaluator sets it from the server (rollout/evaluate.hpp, NarrowObservation).
  std::optional<std::vector<std::string>> keys;
  // With keys: still render every view and compute every cue the flags above allow, and narrow
  // only what is sent (a video shows the views and their first image cue).
  bool render_unsent = false;
};

// Every key an observation of `config` carries for `task` and worlds of `model` (its flags and
// cues; config.keys aside), the step and episode keys included, in the order sent: each view's
// RGB, cues, intrinsics and extrinsics, then state, joints, privileged keys, prompt, step and
// episode. What a policy may ask for.
std::vector<std::string> ObservationKeys(const task::TaskSpec& task, const sim::WorldModel& model,
                                         const ObservationConfig& config);

// One view: the true camera (what the RGB and depth used) and the one the cues used.
struct View {
  core::Camera camera;
  core::Camera cue_camera;
  core::Image rgb;
  std::vector<float> depth;          // camera z, m, H x W; only when a cue needs it
  std::vector<cue::CueOutput> cues;  // one per Observer::cues(), in that order
  bool cue_tcp_behind_camera = false;
};

struct Frame {
  View front, wrist;
  Eigen::Vector3d ee_pos = Eigen::Vector3d::Zero();  // TCP position, base frame, m
  Eigen::Vector3d ee_ori = Eigen::Vector3d::Zero();  // TCP axis-angle, base frame, rad
  Eigen::Vector2d fingers = Eigen::Vector2d::Zero();  // finger joint positions, m
  Eigen::VectorXd joints;                            // arm joint positions, rad
  double gripper_opening = 1.0;                      // 0 closed .. 1 fully open
};

class Observer {
 public:
  // A renderer of `visual`, the task's world model's shapes (sim::WorldModel::VisualModel() of
  // the model built from `task`); the worlds it then observes must be of that model.
  Observer(const task::TaskSpec& task, const core::VisualModel& visual,
           ObservationConfig config = {});
  // The same, rendering with `renderer` options (multisampling, clip planes) other than the
  // harness's defaults: the render fingerprint's test.
  Observer(const task::TaskSpec& task, const core::VisualModel& visual, ObservationConfig config,
           const render::RendererOptions& renderer);
  ~Observer();

  // Another observer of the same task and configuration, with episode state of its own, that
  // renders with this one's renderer (one set of GL buffers per process): a worker holding
  // several episodes at once gives each its own. Either may be destroyed first.
  std::unique_ptr<Observer> Sibling() const;

  // Per episode: the front camera's azimuth offset from the task's (degrees) and the
  // calibration error the cues are computed with (directions seeded by `seed`). Clears the
  // TCP history the trace cues read.
  void SetEpisode(double azimuth_offset_deg, const cue::Perturbation& perturbation,
                  uint64_t seed);
  // The same with the calibration errors given explicitly: the front camera's in the world
  // frame, the wrist camera's in its mounting link's frame (a suite manifest's episode).
  struct CameraErrors {
    cue::CameraError front, wrist;
  };
  void SetEpisode(double azimuth_offset_deg, const CameraErrors& errors);
  // The errors `perturbation` and `seed` draw (what the first SetEpisode uses).
  static CameraErrors DrawCameraErrors(const cue::Perturbation& perturbation, uint64_t seed);

  // Renders the views and computes the cues for the world's current state, and appends the
  // TCP position to the episode's history (call it once per control step). The frame's
  // buffers are reused by the next call. A pure function of the world's state, the episode
  // settings and the TCP positions of the earlier calls of the episode.
  const Frame& Observe(const sim::World& world, bool render = true);

  // The last Observe's frame (what its caller got), and the TCP positions (base frame, m) the
  // trace cues were computed from, oldest first: the inputs of the frame's cues.
  const Frame& frame() const { return frame_; }
  const std::vector<Eigen::Vector3d>& tcp_history() const { return tcp_history_; }

  // The policy observation of `frame` (copies the images).
  policy::Map ToPolicyObservation(const Frame& frame, const sim::World& world) const;

  // RGB, metric depth and segmentation of one camera (for inspection, not the hot path).
  render::RenderOutput RenderWithDepth(const sim::World& world, const core::Camera& camera);

  const ObservationConfig& config() const { return config_; }
  // Whether the observations carry `key` (config().keys names it, or there is no such list).
  bool Sends(const std::string& key) const;
  const std::vector<cue::CueSpec>& cues() const { return cues_; }  // the cues computed
  int CueIndex(const std::string& name) const;  // index into cues(), -1 if absent
  core::Camera FrontCamera() const;  // the true front camera of this episode
  const render::Renderer& renderer() const;  // what it renders with (its EGL device, triangles)

 private:
  Observer(const Observer&) = default;  // Sibling() only: a copy shares the renderer
  Observer& operator=(const Observer&) = delete;

  // What is made of one view, from the configuration and its keys.
  struct ViewPlan {
    bool render = false;  // its RGB (and depth where a computed cue needs it) is drawn
    bool rgb = false, intrinsics = false, extrinsics = false;  // sent
    std::vector<bool> cues_sent, cues_computed;  // per cues_
    bool any() const;  // anything of the view is made
  };
  ViewPlan PlanView(bool enabled, const std::string& image_key, const char* camera_name) const;

  const task::TaskSpec* task_;
  ObservationConfig config_;
  std::vector<cue::CueSpec> cues_;
  std::optional<std::set<std::string>> keys_;  // config_.keys, for lookups
  ViewPlan front_plan_, wrist_plan_;
  bool need_depth_ = false;
  int history_length_ = 1;
  std::vector<Eigen::Vector3d> tcp_history_;
  std::shared_ptr<render::Renderer> renderer_;
  double azimuth_offset_deg_ = 0.0;
  CameraErrors camera_errors_;
  Frame frame_;
};

// The gripper's opening, 0 closed .. 1 fully open: the finger joints' positions over their
// travel (the master finger and those that mimic it).
double GripperOpening(const sim::World& world);

// The intrinsics a camera spec describes.
core::Intrinsics IntrinsicsOf(const task::CameraIntrinsicsSpec& spec);

}  // namespace axisbench::rollout
