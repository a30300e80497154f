#pragma once
// Calibration perturbation: the camera a cue is computed from when the harness pretends the
// calibration is off. The RGB keeps using the true camera.

#include "axisbench/core/camera.hpp"
#include "axisbench/core/rng.hpp"

namespace axisbench::cue {

// Magnitudes of a calibration error; directions and signs are drawn from the Rng.
struct Perturbation {
  double rotation_deg = 0.0;    // camera rotated about its own centre by this angle
  double translation_cm = 0.0;  // camera centre moved by this distance
  double focal_pct = 0.0;       // fx and fy both scaled by (1 +- focal_pct / 100), in [0, 100)
  double principal_px = 0.0;    // principal point moved by this distance, pixels

  bool is_zero() const {
    return rotation_deg == 0.0 && translation_cm == 0.0 && focal_pct == 0.0 && principal_px == 0.0;
  }
};

// `camera` with `p` applied: the rotation axis (world frame) and the translation direction
// uniform on the sphere, the focal sign + or - with equal odds, the principal point's shift
// direction uniform on the circle. The Rng is advanced by the same draws, in that order,
// whatever the magnitudes, so one seed gives the same directions at every magnitude. A zero
// magnitude leaves its part of the camera untouched bit for bit (a zero Perturbation returns
// `camera` exactly). Throws InputError for negative or non-finite magnitudes or
// focal_pct >= 100.
core::Camera PerturbCamera(const core::Camera& camera, const Perturbation& p, core::Rng& rng);

}  // namespace axisbench::cue
