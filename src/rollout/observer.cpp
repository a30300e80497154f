#include "axisbench/rollout/observer.hpp"

#include <algorithm>
#include <array>

#include "axisbench/core/se3.hpp"
#include "axisbench/render/renderer.hpp"

namespace axisbench::rollout {

core::Intrinsics IntrinsicsOf(const task::CameraIntrinsicsSpec& spec) {
  if (spec.fov_deg) return core::Intrinsics::FromVerticalFov(*spec.fov_deg, spec.width, spec.height);
  core::Intrinsics k;
  k.fx = spec.fx;
  k.fy = spec.fy;
  k.cx = spec.cx;
  k.cy = spec.cy;
  k.width = spec.width;
  k.height = spec.height;
  return k;
}

Observer::Observer(const task::TaskSpec& task, const core::VisualModel& visual,
                   ObservationConfig config)
    : Observer(task, visual, std::move(config), render::RendererOptions{}) {}

Observer::Observer(const task::TaskSpec& task, const core::VisualModel& visual,
                   ObservationConfig config, const render::RendererOptions& renderer)
    : task_(&task),
      config_(std::move(config)),
      renderer_(std::make_shared<render::Renderer>(visual, renderer)) {
  if (config_.cues) cues_ = config_.cue_list ? *config_.cue_list : task.cues;
  if (config_.keys) keys_.emplace(config_.keys->begin(), config_.keys->end());
  front_plan_ = PlanView(config_.front, config_.image_key, "image");
  wrist_plan_ = PlanView(config_.wrist, config_.wrist_image_key, "wrist_image");
  for (size_t i = 0; i < cues_.size(); ++i) {
    if (!front_plan_.cues_computed[i] && !wrist_plan_.cues_computed[i]) continue;
    const cue::CueNeeds needs = cues_[i].needs();
    need_depth_ = need_depth_ || needs.depth;
    history_length_ = std::max(history_length_, needs.history);
  }
}

bool Observer::Sends(const std::string& key) const { return !keys_ || keys_->count(key) > 0; }

bool Observer::ViewPlan::any() const {
  return render || intrinsics || extrinsics ||
         std::find(cues_computed.begin(), cues_computed.end(), true) != cues_computed.end();
}

Observer::ViewPlan Observer::PlanView(bool enabled, const std::string& image_key,
                                      const char* camera_name) const {
  ViewPlan v;
  const std::string camera = std::string("observation/") + camera_name;
  v.rgb = enabled && Sends(image_key);
  v.intrinsics = enabled && config_.cameras && Sends(camera + "_intrinsics");
  v.extrinsics = enabled && config_.cameras && Sends(camera + "_extrinsics");
  v.render = v.rgb || (enabled && config_.render_unsent);
  for (const cue::CueSpec& c : cues_) {
    const bool sent = enabled && Sends(image_key + "_" + c.name);
    const bool computed = sent || (enabled && config_.render_unsent);
    v.cues_sent.push_back(sent);
    v.cues_computed.push_back(computed);
    const cue::CueNeeds needs = c.needs();
    v.render = v.render || (computed && (needs.rgb || needs.depth));
  }
  return v;
}

double GripperOpening(const sim::World& world) {
  const sim::RobotModel& model = world.robot_model();
  const std::string& finger = world.spec().control.finger_joint;
  double span = 0.0, lower = 0.0;
  for (const auto& j : model.joints) {
    const bool master = j.name == finger;
    const bool follower =
        j.mimic && j.mimic->joint >= 0 && model.joints[j.mimic->joint].name == finger;
    if (master || follower) {
      span += j.upper - j.lower;
      lower += j.lower;
    }
  }
  const Eigen::Vector2d f = world.FingerPositions();
  return span > 0 ? std::clamp((f.sum() - lower) / span, 0.0, 1.0) : 1.0;
}

int Observer::CueIndex(const std::string& name) const {
  for (size_t i = 0; i < cues_.size(); ++i) {
    if (cues_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Observer::~Observer() = default;

std::unique_ptr<Observer> Observer::Sibling() const {
  auto out = std::unique_ptr<Observer>(new Observer(*this));
  out->SetEpisode(0.0, {}, 0);
  return out;
}

const render::Renderer& Observer::renderer() const { return *renderer_; }

void Observer::SetEpisode(double azimuth_offset_deg, const cue::Perturbation& perturbation,
                          uint64_t seed) {
  SetEpisode(azimuth_offset_deg, DrawCameraErrors(perturbation, seed));
}

void Observer::SetEpisode(double azimuth_offset_deg, const CameraErrors& errors) {
  azimuth_offset_deg_ = azimuth_offset_deg;
  camera_errors_ = errors;
  tcp_history_.clear();
}

Observer::CameraErrors Observer::DrawCameraErrors(const cue::Perturbation& perturbation,
                                                  uint64_t seed) {
  // One stream per view, so the front camera's error does not depend on the wrist's.
  core::Rng front_rng = core::Rng::ForEpisode(seed, 0);
  core::Rng wrist_rng = core::Rng::ForEpisode(seed, 1);
  CameraErrors e;
  e.front = cue::DrawCameraError(perturbation, front_rng);
  e.wrist = cue::DrawCameraError(perturbation, wrist_rng);
  return e;
}

core::Camera Observer::FrontCamera() const {
  const auto& f = task_->cameras.front;
  core::Camera c;
  c.intrinsics = IntrinsicsOf(f.intrinsics);
  c.X_WC = core::OrbitCamera(f.target, f.distance, f.azimuth_deg + azimuth_offset_deg_,
                             f.elevation_deg);
  return c;
}

const Frame& Observer::Observe(const sim::World& world, bool render) {
  Frame& f = frame_;
  const core::Pose X_tcp = world.TcpPose();
  f.ee_pos = X_tcp.translation();
  f.ee_ori = core::AxisAngleFromRotation(X_tcp.linear());
  f.fingers = world.FingerPositions();
  f.joints = world.ArmPositions();
  f.gripper_opening = GripperOpening(world);
  tcp_history_.push_back(f.ee_pos);
  if (static_cast<int>(tcp_history_.size()) > history_length_) {
    tcp_history_.erase(tcp_history_.begin());
  }

  f.front.camera = FrontCamera();
  f.wrist.camera.intrinsics = IntrinsicsOf(task_->cameras.wrist.intrinsics);
  const core::Pose X_WL = world.LinkPose(task_->cameras.wrist.link);
  f.wrist.camera.X_WC = X_WL;
  // The episode's fixed mis-calibration: the front camera's error in the world frame, the
  // wrist camera's in its mounting link's frame.
  f.front.cue_camera = cue::ApplyCameraError(f.front.camera, camera_errors_.front);
  core::Camera in_link = f.wrist.camera;
  in_link.X_WC = core::Pose::Identity();
  f.wrist.cue_camera = cue::ApplyCameraError(in_link, camera_errors_.wrist);
  f.wrist.cue_camera.X_WC = X_WL * f.wrist.cue_camera.X_WC;
  if (!render) return f;

  // Only the views whose RGB, or a cue drawn from their image or depth, is sent are drawn (all
  // of them with render_unsent).
  const int first = front_plan_.render ? 0 : 1;
  const int count = (front_plan_.render ? 1 : 0) + (wrist_plan_.render ? 1 : 0);
  if (count > 0) {
    const core::VisualFrame visual = world.VisualFrame();
    std::array<core::Camera, 2> cameras = {f.front.camera, f.wrist.camera};
    std::array<render::RenderOutput, 2> outs;
    outs[0].rgb = std::move(f.front.rgb);
    outs[1].rgb = std::move(f.wrist.rgb);
    outs[0].depth = std::move(f.front.depth);
    outs[1].depth = std::move(f.wrist.depth);
    renderer_->RenderViews(visual, std::span(cameras).subspan(first, count),
                           {.depth = need_depth_}, std::span(outs).subspan(first, count));
    f.front.rgb = std::move(outs[0].rgb);
    f.wrist.rgb = std::move(outs[1].rgb);
    f.front.depth = std::move(outs[0].depth);
    f.wrist.depth = std::move(outs[1].depth);
  }
  for (View* v : {&f.front, &f.wrist}) {
    const ViewPlan& plan = v == &f.front ? front_plan_ : wrist_plan_;
    if (!plan.any()) continue;
    v->cue_tcp_behind_camera = !v->cue_camera.Project(f.ee_pos).has_value();
    cue::CueInputs in;
    in.camera = v->cue_camera;
    in.X_W_tcp = X_tcp;
    in.gripper_opening = f.gripper_opening;
    in.rgb = &v->rgb;
    in.depth = v->depth;
    in.tcp_history = tcp_history_;
    v->cues.resize(cues_.size());
    for (size_t i = 0; i < cues_.size(); ++i) {
      if (plan.cues_computed[i]) cue::ComputeCue(cues_[i], in, &v->cues[i]);
    }
  }
  return f;
}

render::RenderOutput Observer::RenderWithDepth(const sim::World& world,
                                               const core::Camera& camera) {
  return renderer_->Render(world.VisualFrame(), camera, {.depth = true, .segmentation = true});
}

namespace {
policy::NdArray ImageArray(const core::Image& image) {
  return policy::NdArray::FromUint8({image.height, image.width, 3}, std::span(image.data));
}
policy::NdArray Float32(const Eigen::MatrixXd& m) { return policy::NdArray::FromMatrix(m, "<f4"); }
policy::NdArray Float32Vector(const Eigen::VectorXd& v) {
  std::vector<float> f(v.data(), v.data() + v.size());
  return policy::NdArray::FromFloat32({static_cast<int64_t>(f.size())}, f);
}

std::string CameraKey(const char* camera_name, const char* what) {
  return std::string("observation/") + camera_name + "_" + what;
}

// The privileged entries of a world or its model (both have the accessors): each object's
// position and quaternion, each articulated object's movable joints.
struct PrivilegedEntry {
  std::string key;
  int object = -1;  // its pose's position (or, with quat, orientation), or
  bool quat = false;
  int articulated = -1;  // this articulated object's `joint`
  std::string joint;
};
template <typename W>
std::vector<PrivilegedEntry> PrivilegedEntries(const W& w) {
  std::vector<PrivilegedEntry> out;
  for (int i = 0; i < w.num_objects(); ++i) {
    const std::string name = w.spec().objects[i].name;
    for (const bool quat : {false, true}) {
      PrivilegedEntry e;
      e.key = "privileged/" + name + (quat ? "_quat" : "_pos");
      e.object = i;
      e.quat = quat;
      out.push_back(std::move(e));
    }
  }
  for (int i = 0; i < w.num_articulated(); ++i) {
    for (const auto& j : w.articulated_model(i).joints) {
      if (!j.movable()) continue;
      PrivilegedEntry e;
      e.key = "privileged/" + w.spec().articulated[i].name + "/" + j.name;
      e.articulated = i;
      e.joint = j.name;
      out.push_back(std::move(e));
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> ObservationKeys(const task::TaskSpec& task, const sim::WorldModel& model,
                                         const ObservationConfig& config) {
  ObservationConfig all = config;
  all.keys.reset();
  std::vector<cue::CueSpec> cues;
  if (all.cues) cues = all.cue_list ? *all.cue_list : task.cues;
  std::vector<std::string> out;
  auto view = [&](bool enabled, const std::string& key, const char* camera_name) {
    if (!enabled) return;
    out.push_back(key);
    for (const auto& c : cues) out.push_back(key + "_" + c.name);
    if (all.cameras) {
      out.push_back(CameraKey(camera_name, "intrinsics"));
      out.push_back(CameraKey(camera_name, "extrinsics"));
    }
  };
  view(all.front, all.image_key, "image");
  view(all.wrist, all.wrist_image_key, "wrist_image");
  out.push_back(all.state_key);
  out.push_back(all.joint_key);
  if (all.privileged) {
    for (const auto& e : PrivilegedEntries(model)) out.push_back(e.key);
  }
  for (const std::string& k : {std::string("prompt"), all.step_key, all.episode_key}) {
    out.push_back(k);
  }
  return out;
}

policy::Map Observer::ToPolicyObservation(const Frame& f, const sim::World& world) const {
  const ObservationConfig& c = config_;
  policy::Map obs;
  auto view = [&](const View& v, const ViewPlan& plan, const std::string& key,
                  const char* camera_name) {
    if (plan.rgb) obs[key] = ImageArray(v.rgb);
    for (size_t i = 0; i < cues_.size() && i < v.cues.size(); ++i) {
      if (!plan.cues_sent[i]) continue;
      const std::string k = key + "_" + cues_[i].name;
      if (cues_[i].format().dtype == cue::CueDtype::kFloat32) {
        const std::vector<int> shape = v.cues[i].FrameShape(cues_[i]);  // its own size
        obs[k] = policy::NdArray::FromFloat32({shape.begin(), shape.end()}, v.cues[i].values);
      } else {
        obs[k] = ImageArray(v.cues[i].image);
      }
    }
    // The camera the cue was computed from: what the policy is told the calibration is.
    if (plan.intrinsics) obs[CameraKey(camera_name, "intrinsics")] = Float32(v.cue_camera.intrinsics.K());
    if (plan.extrinsics) obs[CameraKey(camera_name, "extrinsics")] = Float32(v.cue_camera.T_cw());
  };
  view(f.front, front_plan_, c.image_key, "image");
  view(f.wrist, wrist_plan_, c.wrist_image_key, "wrist_image");
  if (Sends(c.state_key)) {
    Eigen::VectorXd state(8);
    state << f.ee_pos, f.ee_ori, f.fingers;
    obs[c.state_key] = Float32Vector(state);
  }
  if (Sends(c.joint_key)) obs[c.joint_key] = Float32Vector(f.joints);
  if (c.privileged) {
    for (const PrivilegedEntry& e : PrivilegedEntries(world)) {
      if (!Sends(e.key)) continue;
      if (e.articulated >= 0) {
        obs[e.key] = Float32Vector(
            Eigen::VectorXd::Constant(1, world.ArticulatedJointPosition(e.articulated, e.joint)));
        continue;
      }
      const core::Pose X = world.ObjectPose(e.object);
      const Eigen::Quaterniond q(X.linear());
      obs[e.key] = e.quat ? Float32Vector(Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()))
                          : Float32Vector(X.translation());
    }
  }
  if (Sends("prompt")) obs["prompt"] = task_->instruction;
  return obs;
}

}  // namespace axisbench::rollout
