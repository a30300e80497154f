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

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/core/se3.hpp"
#include "axisbench/cue/cue_spec.hpp"

namespace axisbench::cue {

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
                                       const ReticleConfig& config);

// Draws on black into `out` (made the geometry's size).
void DrawReticle(const ReticleGeometry& geometry, const ReticleConfig& config, core::Image* out);

}  // namespace axisbench::cue
