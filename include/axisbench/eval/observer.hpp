#pragma once
// What a policy sees at one control step: the task's front and wrist views rendered from the
// world, their AxisGuide cues (optionally from a mis-calibrated camera), proprioception and
// the cameras' exact K and T_cw; and the msgpack observation built from it (DESIGN.md).

#include <memory>
#include <string>

#include <Eigen/Core>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/cue/perturb.hpp"
#include "axisbench/policy/value.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::render {
class Renderer;
struct RenderOutput;
}

namespace axisbench::eval {

// Which entries an observation carries and under which keys (defaults: openpi's LIBERO keys).
struct ObservationConfig {
  bool front = true;
  bool wrist = true;
  bool cues = true;
  bool cameras = true;     // <view>_intrinsics / <view>_extrinsics
  bool privileged = false;  // privileged/<object>_pos and _quat (for oracle servers)
  std::string image_key = "observation/image";
  std::string wrist_image_key = "observation/wrist_image";
  std::string cue_suffix = "_axis_cue";  // appended to the image keys
  std::string state_key = "observation/state";
  std::string joint_key = "observation/joint_position";
  cue::CueConfig cue;
};

// One view: the true camera (what the RGB used) and the one the cue used.
struct View {
  core::Camera camera;
  core::Camera cue_camera;
  core::Image rgb;
  core::Image cue;
  bool cue_tcp_behind_camera = false;
};

struct Frame {
  View front, wrist;
  Eigen::Vector3d ee_pos = Eigen::Vector3d::Zero();  // TCP position, base frame, m
  Eigen::Vector3d ee_ori = Eigen::Vector3d::Zero();  // TCP axis-angle, base frame, rad
  Eigen::Vector2d fingers = Eigen::Vector2d::Zero();  // finger joint positions, m
  Eigen::VectorXd joints;                            // arm joint positions, rad
};

class Observer {
 public:
  // A renderer for the task's scene (shapes from `world`, which must be built from `task`).
  Observer(const task::TaskSpec& task, const sim::World& world, ObservationConfig config = {});
  ~Observer();

  // Per episode: the front camera's azimuth offset from the task's (degrees) and the
  // calibration error the cues are computed with (directions seeded by `seed`).
  void SetEpisode(double azimuth_offset_deg, const cue::Perturbation& perturbation,
                  uint64_t seed);

  // Renders the views and draws the cues for the world's current state. The frame's buffers
  // are reused by the next call.
  const Frame& Observe(const sim::World& world, bool render = true);

  // The policy observation of `frame` (copies the images).
  policy::Map ToPolicyObservation(const Frame& frame, const sim::World& world) const;

  // RGB, metric depth and segmentation of one camera (for inspection, not the hot path).
  render::RenderOutput RenderWithDepth(const sim::World& world, const core::Camera& camera);

  const ObservationConfig& config() const { return config_; }
  core::Camera FrontCamera() const;  // the true front camera of this episode

 private:
  const task::TaskSpec* task_;
  ObservationConfig config_;
  std::unique_ptr<render::Renderer> renderer_;
  double azimuth_offset_deg_ = 0.0;
  cue::Perturbation perturbation_;
  uint64_t perturbation_seed_ = 0;
  Frame frame_;
};

// The intrinsics a camera spec describes.
core::Intrinsics IntrinsicsOf(const task::CameraIntrinsicsSpec& spec);

}  // namespace axisbench::eval
