#pragma once
// AxisGuide cue images: the robot base-frame axes +x, +y, +z projected into a camera view and
// drawn as arrows in the red, green and blue channels of an RGB image.
//
// Geometry (pixels in the pinhole convention of core/camera.hpp, u right, v down):
//   o      = Pi(p_tcp), or the image centre ((W-1)/2, (H-1)/2) with the `kCenter` anchor;
//   du_k   = Pi(p_tcp + epsilon * e_k) - Pi(p_tcp), k in {x, y, z} (world = robot base axes);
//   d_k    = du_k / |du_k|;
//   arrow k runs from o to o + length_k * d_k in channel k (R = x, G = y, B = z), where
//   length_k = length_px (normalize on) or |du_k| / epsilon * metres_per_arrow (normalize off:
//   the projected length of a `metres_per_arrow` displacement, linearised over epsilon).
// The directions are always those at the TCP; the `kCenter` anchor only moves their origin.
//
// Degenerate cases: a TCP less than core::kMinProjectionDepth in front of the camera gives an
// all-black cue (overlay: the RGB unchanged) and `tcp_behind_camera`; an axis whose epsilon
// displacement projects shorter than `min_projected_px` (nearly along the view ray), or whose
// end point lies behind the camera, is omitted and flagged; arrows leaving the image (or an
// origin outside it) are clipped at the border, the image keeps its size.
//
// Drawing: OpenCV, 8-connected (no anti-aliasing: every cue pixel is 0 or 255 in each channel,
// the same bytes on every machine), sub-pixel end points, each axis on its own channel so
// crossing arrows never bleed into each other.

#include <Eigen/Core>
#include <array>
#include <string>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"

namespace axisbench::cue {

enum class CueAnchor {
  kEef,     // arrows start at the TCP's pixel
  kCenter,  // arrows start at the image centre
};

enum class CueInject {
  kConcat,   // the cue is its own image (black background), sent beside the RGB
  kOverlay,  // the arrows are drawn onto a copy of the RGB
};

// Cue settings; the defaults suit 256 x 256 images.
struct AxisCueConfig {
  CueAnchor anchor = CueAnchor::kEef;
  bool normalize = true;
  CueInject inject = CueInject::kConcat;
  double length_px = 40.0;         // arrow length with normalize on, pixels
  double metres_per_arrow = 0.10;  // normalize off: arrow = projection of this displacement, m
  int thickness_px = 2;            // line thickness, pixels (>= 1)
  double tip_px = 10.0;            // length of each arrowhead stroke, pixels (capped at half
                                   // the arrow's length)
  double epsilon_m = 0.05;         // finite-difference step along each axis, metres
  double min_projected_px = 1.0;   // an axis whose epsilon step projects shorter is omitted

  bool operator==(const AxisCueConfig&) const = default;
};

enum class AxisStatus {
  kDrawn,            // drawn (possibly clipped, or wholly outside the image)
  kTcpBehindCamera,  // nothing drawn: the TCP does not project
  kEndBehindCamera,  // omitted: p_tcp + epsilon * e_k does not project
  kAlongViewRay,     // omitted: |du_k| < min_projected_px
};

struct AxisArrow {
  AxisStatus status = AxisStatus::kTcpBehindCamera;
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // d_k, unit (zero unless computed)
  double projected_px = 0.0;                            // |du_k|, pixels (zero unless computed)
  double length_px = 0.0;                               // drawn length, pixels (zero unless drawn)
  Eigen::Vector2d end_px = Eigen::Vector2d::Zero();     // o + length * d_k
};

// Where and what a cue draws, without pixels.
struct CueGeometry {
  int width = 0, height = 0;                            // the camera's image size
  bool tcp_behind_camera = false;                       // nothing drawn
  Eigen::Vector2d tcp_px = Eigen::Vector2d::Zero();     // Pi(p_tcp), when it projects
  Eigen::Vector2d origin_px = Eigen::Vector2d::Zero();  // o
  bool origin_in_image = false;   // o within [-0.5, W - 0.5] x [-0.5, H - 0.5]
  std::array<AxisArrow, 3> axes;  // x, y, z
};

// The row of the axis type (cue_type.hpp): presets axis_cue, axis_overlay, axis_center,
// axis_raw; format uint8 x 3, kind "image" (concat) or "overlay"; needs the RGB for overlay.
struct CueType;
const CueType& AxisCueType();

// Throws InputError("<where>: <key>: value ... out of range ...") for a parameter out of its range
// (the same ranges ParseCueSpec applies): length_px (0, 10000], metres_per_arrow (0, 100],
// thickness_px [1, 100], tip_px [0, 10000], epsilon_m (0, 100], min_projected_px [0, 10000].
void ValidateAxisCueConfig(const AxisCueConfig& config, const std::string& where = "cue config");

// The arrows of the cue of `camera` for a TCP at `p_W_tcp` (world frame, metres).
// Throws InputError for an invalid config (ValidateAxisCueConfig).
CueGeometry ComputeCueGeometry(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp,
                               const AxisCueConfig& config);

// Draws `geometry` into `out` (made geometry.width x geometry.height, its buffer reused):
// on black for kConcat, onto a copy of `rgb` for kOverlay (where no arrow is, the RGB shows;
// where one is, the cue's pixel replaces it). Throws InputError if kOverlay is asked without an
// `rgb` of the geometry's size.
void DrawCue(const CueGeometry& geometry, const AxisCueConfig& config, const core::Image* rgb,
             core::Image* out);

struct AxisCueResult {
  core::Image image;
  CueGeometry geometry;
};

// ComputeCueGeometry then DrawCue. `rgb` is needed (and only read) for kOverlay.
AxisCueResult MakeAxisCue(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp,
                      const AxisCueConfig& config, const core::Image* rgb = nullptr);

}  // namespace axisbench::cue
