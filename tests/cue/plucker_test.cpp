#include "axisbench/cue/plucker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"

namespace axisbench::cue {
namespace {

constexpr double kDirectionTol = 1e-5;  // float32 ray vs double K^-1 / T_cw, unitless
constexpr double kNormTol = 1e-6;       // |d| - 1, unitless
constexpr double kMomentTol = 1e-5;     // m vs c x d, metres

TEST(PluckerTest, RaysMatchInverseIntrinsicsAndExtrinsicsAtSampledPixels) {
  core::Rng rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    core::Camera cam;
    cam.intrinsics = {.fx = rng.Uniform(150, 300),
                      .fy = rng.Uniform(150, 300),
                      .cx = rng.Uniform(40, 90),
                      .cy = rng.Uniform(30, 70),
                      .width = 128,
                      .height = 96};
    cam.X_WC =
        core::OrbitCamera({rng.Uniform(0.3, 0.7), rng.Uniform(-0.2, 0.2), 0.0},
                          rng.Uniform(0.5, 2.0), rng.Uniform(-180, 180), rng.Uniform(10, 80));
    std::vector<float> rays;
    ComputePluckerRays(cam, &rays);
    ASSERT_EQ(rays.size(), 128u * 96u * 6u);
    // Independent route: K^-1 and the inverse of the exported T_cw.
    const Eigen::Matrix3d K_inv = cam.intrinsics.K().inverse();
    const Eigen::Matrix4d T_wc = cam.T_cw().inverse();
    const Eigen::Vector3d c = T_wc.block<3, 1>(0, 3);
    for (int s = 0; s < 50; ++s) {
      const int u = static_cast<int>(rng.Uniform(0, 128)) % 128;
      const int v = static_cast<int>(rng.Uniform(0, 96)) % 96;
      const Eigen::Vector3d ray_c = K_inv * Eigen::Vector3d(u, v, 1.0);
      const Eigen::Vector3d d = (T_wc.block<3, 3>(0, 0) * ray_c).normalized();
      const float* p = rays.data() + (static_cast<size_t>(v) * 128 + u) * 6;
      const Eigen::Vector3d got_d(p[0], p[1], p[2]), got_m(p[3], p[4], p[5]);
      EXPECT_LE((got_d - d).cwiseAbs().maxCoeff(), kDirectionTol) << "pixel " << u << "," << v;
      EXPECT_NEAR(got_d.norm(), 1.0, kNormTol);
      EXPECT_LE((got_m - c.cross(got_d)).cwiseAbs().maxCoeff(), kMomentTol);
      // The ray really passes through the pixel: a point along it projects back onto (u, v).
      const auto back = cam.Project(c + 0.7 * d);
      ASSERT_TRUE(back.has_value());
      EXPECT_LE((*back - Eigen::Vector2d(u, v)).norm(), 1e-6);
    }
  }
}

TEST(PluckerTest, DirectionImageMapsAxesToColour) {
  std::vector<float> rays = {1, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0};  // 2 x 1 pixels
  core::Image img;
  PluckerDirectionImage(rays, 2, 1, &img);
  ASSERT_EQ(img.width, 2);
  EXPECT_EQ(img.data[0], 255);
  EXPECT_EQ(img.data[1], 128);
  EXPECT_EQ(img.data[2], 0);
  EXPECT_EQ(img.data[4], 255);
  EXPECT_THROW(PluckerDirectionImage(rays, 3, 1, &img), InputError);
}

}  // namespace
}  // namespace axisbench::cue
