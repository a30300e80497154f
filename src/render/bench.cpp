#include "axisbench/render/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "axisbench/core/error.hpp"

namespace axisbench::render {
namespace {

using core::Pose;
using core::ShapeKind;
using Eigen::Vector3d;

// Pose of a z-axis primitive (cylinder, capsule) spanning the segment a -> b.
Pose Between(const Vector3d& a, const Vector3d& b) {
  Pose X = Pose::Identity();
  X.translation() = 0.5 * (a + b);
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), b - a).toRotationMatrix();
  return X;
}

// Pose of a z-axis primitive at `p` with its axis along `axis`.
Pose Along(const Vector3d& p, const Vector3d& axis) {
  Pose X = Pose::Identity();
  X.translation() = p;
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
  return X;
}

Pose At(const Vector3d& p, double yaw = 0.0) {
  Pose X = Pose::Identity();
  X.translation() = p;
  X.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

class SceneBuilder {
 public:
  // Adds a shape and returns its index.
  size_t Add(ShapeKind kind, const Vector3d& size, const Eigen::Vector4f& rgba, int segment,
             const std::string& name) {
    core::VisualShape s;
    s.kind = kind;
    s.size = size;
    s.rgba = rgba;
    s.segment_id = segment;
    s.name = name;
    model.shapes.push_back(s);
    return model.shapes.size() - 1;
  }
  core::VisualModel model;
};

}  // namespace

RenderBenchResult TimeObservations(int views, const std::function<void(size_t k)>& observe,
                                   const std::function<void(size_t k)>& prepare,
                                   const RenderBenchOptions& options) {
  if (views <= 0 || options.observations <= 0 || options.repeats <= 0 ||
      options.warmup_observations < 0) {
    throw InputError("render benchmark: views, observations and repeats must be positive");
  }
  size_t k = 0;
  for (int i = 0; i < options.warmup_observations; ++i, ++k) {
    if (prepare) prepare(k);
    observe(k);
  }
  RenderBenchResult result;
  for (int r = 0; r < options.repeats; ++r) {
    std::chrono::steady_clock::duration elapsed{0};
    for (int i = 0; i < options.observations; ++i, ++k) {
      if (prepare) prepare(k);
      const auto start = std::chrono::steady_clock::now();
      observe(k);
      elapsed += std::chrono::steady_clock::now() - start;
    }
    result.repeat_observations_per_s.push_back(
        options.observations / std::chrono::duration<double>(elapsed).count());
  }
  std::vector<double> sorted = result.repeat_observations_per_s;
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size() / 2;
  result.observations_per_s =
      sorted.size() % 2 == 1 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  result.renders_per_s = result.observations_per_s * static_cast<double>(views);
  result.ms_per_observation = 1000.0 / result.observations_per_s;
  result.views = views;
  result.observations = options.observations;
  return result;
}

RenderBenchResult BenchRenderViews(Renderer& renderer, std::span<const BenchObservation> stream,
                                   const RenderBenchOptions& options,
                                   const ObservationCallback& per_observation) {
  if (stream.empty()) throw InputError("render benchmark: the observation stream is empty");
  const size_t views = stream.front().cameras.size();
  for (const BenchObservation& o : stream) {
    if (o.cameras.size() != views || views == 0) {
      throw InputError(
          "render benchmark: every observation needs the same, non-zero number "
          "of cameras");
    }
  }
  std::vector<RenderOutput> outs(views);
  const RenderRequest request{.depth = options.depth};
  const auto observe = [&](size_t k) {
    const BenchObservation& o = stream[k % stream.size()];
    renderer.RenderViews(o.frame, o.cameras, request, outs);
    if (per_observation) per_observation(o, outs);
  };
  RenderBenchResult result = TimeObservations(static_cast<int>(views), observe, {}, options);
  result.triangles = renderer.num_triangles();
  return result;
}

SyntheticScene MakeSyntheticBenchScene(int num_frames, int width, int height) {
  if (num_frames <= 0) throw InputError("synthetic bench scene: num_frames must be positive");
  SceneBuilder b;
  const Eigen::Vector4f wood(0.62f, 0.45f, 0.30f, 1.0f), steel(0.75f, 0.77f, 0.80f, 1.0f),
      blue(0.20f, 0.45f, 0.75f, 1.0f), dark(0.15f, 0.15f, 0.17f, 1.0f),
      grey(0.45f, 0.45f, 0.47f, 1.0f);

  // Static scenery (segment 1: table and room).
  std::vector<std::pair<size_t, Pose>> fixed;
  auto fix = [&](size_t i, const Pose& X) { fixed.emplace_back(i, X); };
  fix(b.Add(ShapeKind::kBox, {4.0, 4.0, 0.02}, grey, 1, "floor"), At({0.5, 0, -0.76}));
  fix(b.Add(ShapeKind::kBox, {3.0, 0.05, 2.0}, {0.80f, 0.80f, 0.78f, 1.0f}, 1, "wall"),
      At({0.5, 1.4, 0.25}));
  fix(b.Add(ShapeKind::kBox, {0.8, 1.0, 0.04}, wood, 1, "table/top"), At({0.55, 0, -0.02}));
  for (int k = 0; k < 4; ++k) {
    const double x = k % 2 ? 0.9 : 0.2, y = k / 2 ? 0.45 : -0.45;
    fix(b.Add(ShapeKind::kBox, {0.04, 0.04, 0.7}, wood, 1, "table/leg"), At({x, y, -0.39}));
  }
  for (int k = 0; k < 4; ++k) {  // edge rails
    const bool along_x = k < 2;
    const Vector3d size = along_x ? Vector3d(0.8, 0.02, 0.03) : Vector3d(0.02, 1.0, 0.03);
    const Vector3d p = along_x ? Vector3d(0.55, k == 0 ? -0.5 : 0.5, 0.015)
                               : Vector3d(k == 2 ? 0.15 : 0.95, 0.0, 0.015);
    fix(b.Add(ShapeKind::kBox, size, wood, 1, "table/rail"), At(p));
  }
  // Task objects (segments 100+).
  fix(b.Add(ShapeKind::kCylinder, {0.06, 0.06, 0.05}, {0.85f, 0.30f, 0.25f, 1.0f}, 100, "bowl"),
      At({0.55, 0.12, 0.025}));
  fix(b.Add(ShapeKind::kBox, {0.05, 0.05, 0.05}, {0.30f, 0.70f, 0.35f, 1.0f}, 101, "cube"),
      At({0.45, -0.15, 0.025}, 0.4));
  fix(b.Add(ShapeKind::kSphere, {0.03, 0.03, 0.03}, {0.90f, 0.80f, 0.20f, 1.0f}, 102, "ball"),
      At({0.65, -0.05, 0.03}));
  fix(b.Add(ShapeKind::kCylinder, {0.09, 0.09, 0.01}, {0.9f, 0.9f, 0.9f, 1.0f}, 103, "plate"),
      At({0.70, 0.25, 0.005}));
  fix(b.Add(ShapeKind::kBox, {0.12, 0.12, 0.002}, {0.2f, 0.2f, 0.8f, 1.0f}, 104, "target"),
      At({0.40, 0.28, 0.001}));
  fix(b.Add(ShapeKind::kCylinder, {0.035, 0.035, 0.09}, blue, 105, "mug/body"),
      At({0.80, -0.25, 0.045}));
  fix(b.Add(ShapeKind::kBox, {0.015, 0.04, 0.05}, blue, 105, "mug/handle"),
      At({0.80, -0.29, 0.045}));
  fix(b.Add(ShapeKind::kBox, {0.04, 0.08, 0.03}, {0.6f, 0.3f, 0.7f, 1.0f}, 106, "block_a"),
      At({0.35, -0.30, 0.015}, -0.3));
  fix(b.Add(ShapeKind::kBox, {0.03, 0.03, 0.09}, {0.9f, 0.5f, 0.1f, 1.0f}, 107, "block_b"),
      At({0.75, 0.05, 0.045}));

  // The arm (segments 2..): UR5e link lengths, primitive visuals.
  constexpr double kD1 = 0.1625, kA2 = 0.425, kA3 = 0.3922, kWristDrop = 0.30;
  auto add = [&](ShapeKind kind, const Vector3d& size, const Eigen::Vector4f& rgba, int seg,
                 const char* name) { return b.Add(kind, size, rgba, seg, name); };
  const size_t pedestal = add(ShapeKind::kCylinder, {0.09, 0.09, 0.02}, dark, 2, "robot/pedestal");
  const size_t base = add(ShapeKind::kCylinder, {0.075, 0.075, 0.09}, steel, 2, "robot/base");
  const size_t shoulder =
      add(ShapeKind::kCylinder, {0.065, 0.065, 0.15}, blue, 3, "robot/shoulder");
  const size_t shoulder_cap =
      add(ShapeKind::kSphere, {0.06, 0.06, 0.06}, steel, 3, "robot/shoulder_cap");
  const size_t upper = add(ShapeKind::kCapsule, {0.05, 0.05, kA2}, steel, 4, "robot/upper_arm");
  const size_t elbow = add(ShapeKind::kCylinder, {0.055, 0.055, 0.12}, blue, 4, "robot/elbow");
  const size_t fore = add(ShapeKind::kCapsule, {0.04, 0.04, kA3}, steel, 5, "robot/forearm");
  const size_t wrist1 = add(ShapeKind::kCylinder, {0.045, 0.045, 0.10}, blue, 6, "robot/wrist_1");
  const size_t wrist2 = add(ShapeKind::kCylinder, {0.045, 0.045, 0.10}, blue, 7, "robot/wrist_2");
  const size_t wrist3 = add(ShapeKind::kCylinder, {0.04, 0.04, 0.05}, steel, 8, "robot/wrist_3");
  const size_t flange = add(ShapeKind::kCylinder, {0.032, 0.032, 0.01}, dark, 8, "robot/flange");
  const size_t coupling =
      add(ShapeKind::kCylinder, {0.035, 0.035, 0.02}, dark, 9, "gripper/coupling");
  const size_t body = add(ShapeKind::kBox, {0.05, 0.12, 0.06}, dark, 9, "gripper/body");
  const size_t finger_l = add(ShapeKind::kBox, {0.02, 0.01, 0.07}, steel, 10, "gripper/finger_l");
  const size_t finger_r = add(ShapeKind::kBox, {0.02, 0.01, 0.07}, steel, 11, "gripper/finger_r");
  const size_t pad_l = add(ShapeKind::kBox, {0.018, 0.004, 0.02}, dark, 10, "gripper/pad_l");
  const size_t pad_r = add(ShapeKind::kBox, {0.018, 0.004, 0.02}, dark, 11, "gripper/pad_r");
  const size_t mount = add(ShapeKind::kBox, {0.03, 0.04, 0.02}, dark, 12, "camera/mount");
  const size_t cam_body = add(ShapeKind::kBox, {0.025, 0.09, 0.025}, dark, 12, "camera/body");
  const size_t lens = add(ShapeKind::kCylinder, {0.008, 0.008, 0.01}, grey, 12, "camera/lens");

  SyntheticScene scene;
  scene.model = b.model;
  core::Camera front;
  front.intrinsics = core::Intrinsics::FromVerticalFov(45.0, width, height);
  front.X_WC = core::OrbitCamera({0.5, 0.0, 0.05}, 1.3, 0.0, 35.0);
  core::Camera wrist;
  wrist.intrinsics = core::Intrinsics::FromVerticalFov(70.0, width, height);

  for (int f = 0; f < num_frames; ++f) {
    const double t = 2.0 * M_PI * f / num_frames;
    const Vector3d p_tcp(0.5 + 0.12 * std::cos(t), 0.18 * std::sin(t),
                         0.12 + 0.05 * std::sin(2 * t));
    // Planar two-link inverse kinematics for the wrist point above the TCP.
    const Vector3d p_w = p_tcp + Vector3d(0, 0, kWristDrop);
    const double yaw = std::atan2(p_w.y(), p_w.x());
    const Vector3d radial(std::cos(yaw), std::sin(yaw), 0.0), lateral(-radial.y(), radial.x(), 0);
    const double r = std::hypot(p_w.x(), p_w.y()), z = p_w.z() - kD1;
    const double c3 =
        std::clamp((r * r + z * z - kA2 * kA2 - kA3 * kA3) / (2 * kA2 * kA3), -1.0, 1.0);
    const double q3 = -std::acos(c3);  // elbow up
    const double q2 = std::atan2(z, r) - std::atan2(kA3 * std::sin(q3), kA2 + kA3 * std::cos(q3));
    const Vector3d p_s(0, 0, kD1);
    const Vector3d p_e = p_s + kA2 * (std::cos(q2) * radial + Vector3d(0, 0, std::sin(q2)));

    std::vector<Pose> X(scene.model.shapes.size(), Pose::Identity());
    for (const auto& [i, Xi] : fixed) X[i] = Xi;
    X[pedestal] = At({0, 0, 0.01});
    X[base] = At({0, 0, 0.045}, yaw);
    X[shoulder] = Along(p_s, lateral);
    X[shoulder_cap] = At(p_s + 0.08 * lateral);
    X[upper] = Between(p_s + 0.1 * lateral, p_e + 0.1 * lateral);
    X[elbow] = Along(p_e + 0.05 * lateral, lateral);
    X[fore] = Between(p_e, p_w);
    X[wrist1] = Along(p_w, lateral);
    X[wrist2] = Along(p_w - Vector3d(0, 0, 0.08), Vector3d::UnitZ());
    X[wrist3] = Along(p_w - Vector3d(0, 0, 0.15), Vector3d::UnitZ());
    X[flange] = Along(p_w - Vector3d(0, 0, 0.165), Vector3d::UnitZ());
    X[coupling] = Along(p_tcp + Vector3d(0, 0, 0.13), Vector3d::UnitZ());
    X[body] = At(p_tcp + Vector3d(0, 0, 0.09), yaw);
    for (int side : {-1, 1}) {
      const Vector3d offset = side * 0.025 * lateral;
      X[side < 0 ? finger_l : finger_r] = At(p_tcp + offset + Vector3d(0, 0, 0.025), yaw);
      X[side < 0 ? pad_l : pad_r] = At(p_tcp + 0.8 * offset, yaw);
    }
    // In front of the gripper body, at its top, seeing the fingertips (the TCP) near the
    // bottom of the image.
    const Vector3d p_cam = p_tcp + 0.06 * radial + Vector3d(0, 0, 0.12);
    X[mount] = At(p_cam + Vector3d(0, 0, 0.02), yaw);
    X[cam_body] = At(p_cam + Vector3d(0, 0, 0.035), yaw);
    X[lens] = Along(p_cam + Vector3d(0, 0, 0.018), Vector3d::UnitZ());

    BenchObservation o;
    o.frame.X_WS = std::move(X);
    o.p_W_tcp = p_tcp;
    wrist.X_WC = core::LookAt(p_cam, p_tcp + 0.04 * radial - Vector3d(0, 0, 0.2), radial);
    o.cameras = {front, wrist};
    scene.stream.push_back(std::move(o));
  }
  return scene;
}

}  // namespace axisbench::render
