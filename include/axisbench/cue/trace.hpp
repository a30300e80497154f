#pragma once
// The trace cue (in the spirit of TraceVLA): the polyline through the pixels of the TCP's
// positions over the last N control steps, drawn on black, older segments fainter
// (TraceConfig). Points that do not project (behind the camera) break the line there.

#include <span>
#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/cue/cue_spec.hpp"

namespace axisbench::cue {

// The projected points the trace joins: the last min(N, history size) entries of
// `tcp_history` (oldest first), nullopt where a point does not project.
std::vector<std::optional<Eigen::Vector2d>> TracePoints(
    const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
    const TraceConfig& config);

// Draws the trace into `out` (made the camera's image size). A single point (or a segment of
// zero length) is drawn as a dot. Throws InputError for an invalid config or empty history.
void DrawTrace(const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
               const TraceConfig& config, core::Image* out);

}  // namespace axisbench::cue
