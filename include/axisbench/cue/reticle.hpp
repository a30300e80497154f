#pragma once
// The reticle cue (in the spirit of AimBot): on a view, the line from the TCP's pixel along
// the projected tool approach axis (+z of the TCP frame) to the first scene point the ray
// reaches, and a crosshair there; its colour encodes the gripper opening.
//
// The ray p(s) = p_tcp + s * a_W, s in [0, max_range_m], is marched in steps of step_m. A
// sample hits when it projects into the image onto a pixel with depth D (camera z, not
// background) and its own camera z is at least D - depth_tolerance_m (it has reached or passed
// the visible surface); the first hit is refined by bisection on s, between the last sample in
// front, to where the ray meets the depth (camera z = D). The ray ends without a hit
// when it leaves the image, passes behind the camera or runs out of range; then the line is
// drawn to its last sample inside the image and no crosshair. Pixels are looked up at the
// nearest pixel centre. Everything uses the cue's camera; the depth comes from the renderer.

#include <span>
#include <string>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue {

// The reticle: from the TCP along the tool's approach axis (+z of the TCP frame) to the first
// scene point the rendered depth shows, a crosshair there; colour from the gripper opening.
struct ReticleCueConfig {
  double max_range_m = 1.5;          // the ray is followed this far from the TCP, m
  double step_m = 0.005;             // march step along the ray, m (then refined by bisection)
  double depth_tolerance_m = 0.003;  // a ray point this close in front of the scene counts as on it
  int thickness_px = 2;              // line thickness, pixels (>= 1)
  double crosshair_px = 6.0;         // half-length of each crosshair stroke, pixels
  Rgb open_rgb = {0, 255, 0};        // colour with the gripper fully open
  Rgb closed_rgb = {255, 0, 0};      // fully closed (linear in between)

  bool operator==(const ReticleCueConfig&) const = default;
};

// The row of the reticle type (cue_type.hpp): preset reticle; uint8 x 3 "image"; needs depth.
const CueType& ReticleCueType();

// Throws InputError("<where>: <key>: value ... out of range ...") for a parameter out of its range
// (those ParseCueSpec applies): max_range_m (0, 100], step_m (0, max_range_m],
// depth_tolerance_m [0, 100], thickness_px [1, 100], crosshair_px [0, 10000].
void ValidateReticleCueConfig(const ReticleCueConfig& config,
                              const std::string& where = "reticle config");

struct ReticleGeometry {
  int width = 0, height = 0;
  bool tcp_behind_camera = false;                      // nothing drawn
  Eigen::Vector2d start_px = Eigen::Vector2d::Zero();  // the TCP's pixel
  bool hit = false;                                    // the ray reached the scene
  double range_m = 0.0;                                // s at the end point
  Eigen::Vector3d end_W = Eigen::Vector3d::Zero();     // p(range_m), base frame
  Eigen::Vector2d end_px = Eigen::Vector2d::Zero();    // its pixel
  Rgb rgb = {0, 0, 0};                                 // line colour
};

// Throws InputError if `depth` is not width * height values or the config is invalid.
ReticleGeometry ComputeReticleGeometry(const core::Camera& camera, const core::Pose& X_W_tcp,
                                       std::span<const float> depth, double gripper_opening,
                                       const ReticleCueConfig& config);

// Draws on black into `out` (made the geometry's size).
void DrawReticle(const ReticleGeometry& geometry, const ReticleCueConfig& config, core::Image* out);

}  // namespace axisbench::cue
