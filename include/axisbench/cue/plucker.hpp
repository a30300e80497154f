#pragma once
// Per-pixel camera rays in Plücker coordinates (camera conditioning in the spirit of "Know
// Your Camera"): for pixel (u, v) (pixel-centre convention of core/camera.hpp), the unit ray
// direction through the pixel centre d = R_WC K^-1 [u, v, 1]^T / |K^-1 [u, v, 1]^T| and its
// moment m = c x d about the base origin, c the camera centre; both in the world (robot base)
// frame. Layout: H x W x 6 float32, row-major, [dx, dy, dz, mx, my, mz] per pixel.

#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/image.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue {

// The plucker rays: those of the pixel centres of a size_px x size_px grid covering the
// view's image (the camera's intrinsics resized, core::Intrinsics::Resized), or of the
// camera's own pixels when size_px is 0.
struct PluckerCueConfig {
  int size_px = 0;  // square grid edge, pixels (0: the camera's width x height; else 1..4096)

  bool operator==(const PluckerCueConfig&) const = default;
};

// The row of the plucker type (cue_type.hpp): presets plucker (size_px 0) and plucker_64;
// float32 x 6 "rays" on the grid; its preview is PluckerDirectionImage.
const CueType& PluckerCueType();

// Fills `out` with H * W * 6 values (resized), H x W the camera's intrinsics' size.
void ComputePluckerRays(const core::Camera& camera, std::vector<float>* out);

// The camera whose pixel centres a plucker grid of edge `size_px` samples: `camera` itself
// when size_px is 0, else its intrinsics resized to size_px x size_px (the same field of view,
// the pixel-centre convention kept: core::Intrinsics::Resized), its pose unchanged. Throws
// InputError if size_px < 0.
core::Camera PluckerGridCamera(const core::Camera& camera, int size_px);

// A false-colour picture of the directions for inspection: channel k = (d_k + 1) / 2 * 255
// (x red, y green, z blue). Throws InputError if `rays` is not width * height * 6 values.
void PluckerDirectionImage(const std::vector<float>& rays, int width, int height, core::Image* out);

}  // namespace axisbench::cue
