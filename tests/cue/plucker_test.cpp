#include "axisbench/cue/plucker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/cue/cue.hpp"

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

// A plucker cue with its own resolution samples the pixel centres of a size x size grid over
// the same image: grid pixel (i, j) is the camera's pixel u = (i + 0.5) W / size - 0.5,
// v = (j + 0.5) H / size - 0.5 (core/camera.hpp's pixel-centre convention), checked here
// against K^-1 and T_cw of the full-resolution camera, not through Intrinsics::Resized.
TEST(PluckerTest, OwnResolutionGivesTheRaysOfTheScaledCamera) {
  core::Rng rng(19);
  for (const int size : {64, 37, 300}) {
    core::Camera cam;
    cam.intrinsics = {.fx = rng.Uniform(200, 300),
                      .fy = rng.Uniform(200, 300),
                      .cx = rng.Uniform(100, 150),
                      .cy = rng.Uniform(80, 110),
                      .width = 256,
                      .height = 192};
    cam.X_WC = core::OrbitCamera({0.5, 0.0, 0.05}, 1.3, rng.Uniform(-45, 45), 45.0);
    CueSpec spec = MakeCueSpec("p", PluckerCueConfig{.size_px = size});
    CueInputs in;
    in.camera = cam;
    CueOutput out;
    ComputeCue(spec, in, &out);
    ASSERT_EQ(out.values_width, size);
    ASSERT_EQ(out.values_height, size);
    ASSERT_EQ(out.values.size(), static_cast<size_t>(size) * size * 6);
    EXPECT_EQ(out.FrameShape(spec), (std::vector<int>{size, size, 6}));
    const Eigen::Matrix3d K_inv = cam.intrinsics.K().inverse();
    const Eigen::Matrix4d T_wc = cam.T_cw().inverse();
    const Eigen::Vector3d c = T_wc.block<3, 1>(0, 3);
    double worst_d = 0, worst_norm = 0, worst_m = 0;
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i) {
        const double u = (i + 0.5) * 256.0 / size - 0.5, v = (j + 0.5) * 192.0 / size - 0.5;
        const Eigen::Vector3d d =
            (T_wc.block<3, 3>(0, 0) * (K_inv * Eigen::Vector3d(u, v, 1.0))).normalized();
        const float* p = out.values.data() + (static_cast<size_t>(j) * size + i) * 6;
        const Eigen::Vector3d got_d(p[0], p[1], p[2]), got_m(p[3], p[4], p[5]);
        worst_d = std::max(worst_d, (got_d - d).cwiseAbs().maxCoeff());
        worst_norm = std::max(worst_norm, std::abs(got_d.norm() - 1.0));
        worst_m = std::max(worst_m, (got_m - c.cross(got_d)).cwiseAbs().maxCoeff());
      }
    }
    EXPECT_LE(worst_d, kDirectionTol) << "size " << size;
    EXPECT_LE(worst_norm, kNormTol) << "size " << size;
    EXPECT_LE(worst_m, kMomentTol) << "size " << size;
    // The grid's corner rays point at the image's corners: the first grid pixel's centre is
    // half a grid pixel inside the top-left corner of the image.
    const double half_u = 0.5 * 256.0 / size, half_v = 0.5 * 192.0 / size;
    const auto back =
        cam.Project(c + 0.9 * Eigen::Vector3d(out.values[0], out.values[1], out.values[2]));
    ASSERT_TRUE(back.has_value());
    EXPECT_LE((*back - Eigen::Vector2d(-0.5 + half_u, -0.5 + half_v)).norm(), 1e-3);

    // size_px 0 is the camera's own grid, bit for bit ComputePluckerRays.
    spec.config_as<PluckerCueConfig>().size_px = 0;
    ComputeCue(spec, in, &out);
    std::vector<float> full;
    ComputePluckerRays(cam, &full);
    EXPECT_EQ(out.values, full);
    EXPECT_EQ(out.FrameShape(spec), (std::vector<int>{192, 256, 6}));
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
