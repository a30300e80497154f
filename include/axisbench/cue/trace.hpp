#pragma once
// The trace cue (in the spirit of TraceVLA): the polyline through the pixels of the TCP's
// positions over the last N control steps, drawn on black, older segments fainter
// (TraceCueConfig). Points that do not project (behind the camera) break the line there.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue {

// The trace: the TCP's projected pixels over the last `length` control steps (the current one
// included), joined by segments; a segment's brightness falls linearly with its age from 1
// (newest) to `min_brightness` (oldest).
struct TraceCueConfig {
  int length = 10;               // N, control steps (>= 1)
  int thickness_px = 2;          // pixels (>= 1)
  double min_brightness = 0.25;  // (0, 1]
  Rgb rgb = {255, 255, 0};       // colour at full brightness

  bool operator==(const TraceCueConfig&) const = default;
};

// The row of the trace type (cue_type.hpp): preset trace; uint8 x 3 "image"; needs `length`
// steps of TCP history.
const CueType& TraceCueType();

// Throws InputError("<where>: <key>: value ... out of range ...") for a parameter out of its range
// (those ParseCueSpec applies): length [1, 10000], thickness_px [1, 100], min_brightness (0, 1].
void ValidateTraceCueConfig(const TraceCueConfig& config,
                            const std::string& where = "trace config");

// The projected points the trace joins: the last min(N, history size) entries of
// `tcp_history` (oldest first), nullopt where a point does not project.
std::vector<std::optional<Eigen::Vector2d>> TracePoints(
    const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
    const TraceCueConfig& config);

// Draws the trace into `out` (made the camera's image size). A single point (or a segment of
// zero length) is drawn as a dot. Throws InputError for an invalid config or empty history.
void DrawTrace(const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
               const TraceCueConfig& config, core::Image* out);

}  // namespace axisbench::cue
