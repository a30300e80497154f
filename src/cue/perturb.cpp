#include "axisbench/cue/perturb.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {

core::Camera PerturbCamera(const core::Camera& camera, const Perturbation& p, core::Rng& rng) {
  auto check = [](const char* key, double v, double max) {
    if (!(v >= 0.0 && v < max)) {
      std::ostringstream s;
      s << "calibration perturbation: " << key << " must be in [0, " << max << "), got " << v;
      throw InputError(s.str());
    }
  };
  constexpr double kHuge = 1e300;  // finite
  check("rotation_deg", p.rotation_deg, kHuge);
  check("translation_cm", p.translation_cm, kHuge);
  check("focal_pct", p.focal_pct, 100.0);
  check("principal_px", p.principal_px, kHuge);

  // Fixed draws, whatever the magnitudes.
  const Eigen::Vector3d axis_W = rng.UnitVector();
  const Eigen::Vector3d shift_W = rng.UnitVector();
  const double focal_sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
  const double principal_angle = rng.Uniform(0.0, 2.0 * M_PI);

  core::Camera out = camera;
  if (p.rotation_deg != 0.0) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(p.rotation_deg * M_PI / 180.0, axis_W).toRotationMatrix();
    out.X_WC.linear() = R * camera.X_WC.linear();  // about the camera centre
  }
  if (p.translation_cm != 0.0) {
    out.X_WC.translation() = camera.X_WC.translation() + 0.01 * p.translation_cm * shift_W;
  }
  if (p.focal_pct != 0.0) {
    const double scale = 1.0 + focal_sign * p.focal_pct / 100.0;
    out.intrinsics.fx = camera.intrinsics.fx * scale;
    out.intrinsics.fy = camera.intrinsics.fy * scale;
  }
  if (p.principal_px != 0.0) {
    out.intrinsics.cx = camera.intrinsics.cx + p.principal_px * std::cos(principal_angle);
    out.intrinsics.cy = camera.intrinsics.cy + p.principal_px * std::sin(principal_angle);
  }
  return out;
}

}  // namespace axisbench::cue
