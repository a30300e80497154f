#pragma once
// Shared helpers of the render tests: one EGL context per test process (as in a worker) and
// small scene builders.

#include <memory>
#include <string>

#include "axisbench/core/visual.hpp"
#include "axisbench/render/egl_context.hpp"

namespace axisbench::render::testing {

// The process's context, created on first use (Mesa llvmpipe on CPU-only machines).
inline std::shared_ptr<EglContext> SharedContext() {
  static std::shared_ptr<EglContext> context = std::make_shared<EglContext>();
  return context;
}

inline core::VisualShape Shape(core::ShapeKind kind, const Eigen::Vector3d& size, int segment_id,
                               const Eigen::Vector4f& rgba = {0.8f, 0.3f, 0.2f, 1.0f}) {
  core::VisualShape s;
  s.kind = kind;
  s.size = size;
  s.segment_id = segment_id;
  s.rgba = rgba;
  s.name = "shape_" + std::to_string(segment_id);
  return s;
}

inline core::Pose Translation(const Eigen::Vector3d& p) {
  core::Pose X = core::Pose::Identity();
  X.translation() = p;
  return X;
}

}  // namespace axisbench::render::testing
