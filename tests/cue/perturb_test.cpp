#include "axisbench/cue/perturb.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "cue/arrow_measure.hpp"

namespace axisbench::cue {
namespace {

using core::Camera;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kAnchorTolPx = 1.0;       // measured anchor vs perturbed projection, pixels
constexpr double kMinAnchorShiftPx = 5.0;  // a 6 deg / 3 cm error moves the anchor this much
constexpr double kMagnitudeTol = 1e-9;     // perturbation sizes, degrees, metres, pixels

Camera FrontCamera() {
  Camera c;
  c.intrinsics = core::Intrinsics::FromVerticalFov(50.0, 256, 256);
  c.X_WC = core::OrbitCamera({0.5, 0.0, 0.1}, 0.9, 15.0, 35.0);
  return c;
}

bool BitEqual(const Camera& a, const Camera& b) {
  return std::memcmp(&a.intrinsics, &b.intrinsics, sizeof(a.intrinsics)) == 0 &&
         std::memcmp(a.X_WC.matrix().data(), b.X_WC.matrix().data(), 16 * sizeof(double)) == 0;
}

TEST(PerturbCameraTest, ZeroPerturbationIsIdentityBitForBit) {
  const Camera cam = FrontCamera();
  core::Rng rng(1);
  const Camera same = PerturbCamera(cam, {}, rng);
  EXPECT_TRUE(BitEqual(same, cam));
  const Vector3d p_tcp(0.55, 0.05, 0.12);
  EXPECT_TRUE(MakeAxisCue(same, p_tcp, {}).image == MakeAxisCue(cam, p_tcp, {}).image);
}

TEST(PerturbCameraTest, MagnitudesAreExactAndDirectionsSeeded) {
  const Camera cam = FrontCamera();
  const Perturbation p{
      .rotation_deg = 6.0, .translation_cm = 3.0, .focal_pct = 5.0, .principal_px = 4.0};
  core::Rng rng(7);
  const Camera q = PerturbCamera(cam, p, rng);
  EXPECT_NEAR(core::RotationDistance(cam.X_WC.linear(), q.X_WC.linear()) * 180.0 / M_PI, 6.0,
              kMagnitudeTol);
  EXPECT_NEAR((q.X_WC.translation() - cam.X_WC.translation()).norm(), 0.03, kMagnitudeTol);
  const double ratio = q.intrinsics.fx / cam.intrinsics.fx;
  EXPECT_NEAR(std::abs(ratio - 1.0), 0.05, kMagnitudeTol);
  EXPECT_DOUBLE_EQ(q.intrinsics.fy / cam.intrinsics.fy, ratio);
  EXPECT_NEAR(std::hypot(q.intrinsics.cx - cam.intrinsics.cx, q.intrinsics.cy - cam.intrinsics.cy),
              4.0, kMagnitudeTol);
  EXPECT_EQ(q.intrinsics.width, cam.intrinsics.width);

  core::Rng same_seed(7), other_seed(8);
  EXPECT_TRUE(BitEqual(PerturbCamera(cam, p, same_seed), q));
  EXPECT_FALSE(BitEqual(PerturbCamera(cam, p, other_seed), q));

  // The draws do not depend on the magnitudes: rotation alone gives the same rotation.
  core::Rng rotation_only(7);
  const Camera r = PerturbCamera(cam, {.rotation_deg = 6.0}, rotation_only);
  EXPECT_TRUE(r.X_WC.linear() == q.X_WC.linear());
  EXPECT_TRUE(r.X_WC.translation() == cam.X_WC.translation());
  EXPECT_EQ(rotation_only.NextU64(), same_seed.NextU64());  // same number of draws
}

TEST(PerturbCameraTest, CueAnchorMovesToWhereThePerturbedCameraProjects) {
  const Camera cam = FrontCamera();
  const Vector3d p_tcp(0.5, 0.0, 0.1);
  for (uint64_t seed : {3u, 4u, 5u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    core::Rng rng(seed);
    const Camera perturbed = PerturbCamera(cam, {.rotation_deg = 6.0, .translation_cm = 3.0}, rng);
    const AxisCueResult cue = MakeAxisCue(perturbed, p_tcp, {});
    std::vector<testing::MeasuredArrow> arrows;
    const Vector2d predicted = *perturbed.Project(p_tcp);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(cue.geometry.axes[k].status, AxisStatus::kDrawn);
      arrows.push_back(testing::MeasureArrow(cue.image, k, predicted));
    }
    const Vector2d measured = testing::Intersection(arrows);  // from the pixels alone
    EXPECT_LE((measured - predicted).norm(), kAnchorTolPx)
        << measured.transpose() << " vs " << predicted.transpose();
    EXPECT_GE((measured - *cam.Project(p_tcp)).norm(), kMinAnchorShiftPx);
  }
}

TEST(PerturbCameraTest, RejectsBadMagnitudes) {
  const Camera cam = FrontCamera();
  core::Rng rng(1);
  EXPECT_THROW(PerturbCamera(cam, {.rotation_deg = -1.0}, rng), InputError);
  EXPECT_THROW(PerturbCamera(cam, {.focal_pct = 100.0}, rng), InputError);
  EXPECT_THROW(PerturbCamera(cam, {.translation_cm = NAN}, rng), InputError);
}

}  // namespace
}  // namespace axisbench::cue
