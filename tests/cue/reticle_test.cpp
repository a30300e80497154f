#include "axisbench/cue/reticle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {
namespace {

constexpr double kStartTolPx = 1.0;    // drawn line start vs the TCP's projection, pixels
constexpr double kDepthTolM = 0.004;   // end point's camera z vs the depth image there, m
constexpr double kHeightTolM = 0.004;  // end point's height vs the surface it met, m
constexpr int kSize = 160;             // image side, pixels

// A scene of planes seen by `cam`: the table z = 0 and a box top z = box_z over |x - 0.5|,
// |y| < 0.05 (if box_z > 0). Depth is camera z of the first surface along each pixel's ray.
std::vector<float> PlaneDepth(const core::Camera& cam, double box_z) {
  std::vector<float> depth(kSize * kSize, 0.0f);
  const Eigen::Vector3d c = cam.X_WC.translation();
  for (int v = 0; v < kSize; ++v) {
    for (int u = 0; u < kSize; ++u) {
      const Eigen::Vector3d d = (cam.Unproject(u, v, 1.0) - c);
      if (d.z() >= 0) continue;  // never meets the table
      double t = -c.z() / d.z();
      if (box_z > 0) {
        const double tb = (box_z - c.z()) / d.z();
        const Eigen::Vector3d p = c + tb * d;
        if (std::abs(p.x() - 0.5) < 0.05 && std::abs(p.y()) < 0.05) t = tb;
      }
      depth[v * kSize + u] = static_cast<float>(t);  // d has camera z = 1
    }
  }
  return depth;
}

core::Camera SceneCamera() {
  core::Camera cam;
  cam.intrinsics = core::Intrinsics::FromVerticalFov(60.0, kSize, kSize);
  cam.X_WC = core::OrbitCamera({0.5, 0.0, 0.05}, 1.0, 20.0, 45.0);
  return cam;
}

core::Pose TcpPointingDown(const Eigen::Vector3d& p) {
  core::Pose X = core::Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // +z down
  X.translation() = p;
  return X;
}

double CameraZ(const core::Camera& cam, const Eigen::Vector3d& p) {
  return (cam.T_cw() * p.homogeneous())(2);
}

TEST(ReticleTest, LineStartsAtTcpAndEndsOnTheFirstSurfaceTheDepthShows) {
  const core::Camera cam = SceneCamera();
  const ReticleCueConfig config;
  struct Case {
    double box_z;
    Eigen::Vector3d tcp;
    double surface_z;
  };
  for (const Case& k : {Case{0.0, {0.45, 0.1, 0.3}, 0.0}, Case{0.12, {0.5, 0.0, 0.3}, 0.12},
                        Case{0.12, {0.6, 0.1, 0.25}, 0.0}}) {
    const std::vector<float> depth = PlaneDepth(cam, k.box_z);
    const core::Pose X = TcpPointingDown(k.tcp);
    const ReticleGeometry g = ComputeReticleGeometry(cam, X, depth, 1.0, config);
    ASSERT_TRUE(g.hit) << "tcp " << k.tcp.transpose();
    EXPECT_LE((g.start_px - *cam.Project(k.tcp)).norm(), kStartTolPx);
    EXPECT_NEAR(g.end_W.z(), k.surface_z, kHeightTolM);
    EXPECT_NEAR(g.end_W.x(), k.tcp.x(), 1e-9);  // straight down
    const long u = std::lround(g.end_px.x()), v = std::lround(g.end_px.y());
    EXPECT_NEAR(CameraZ(cam, g.end_W), depth[v * kSize + u], kDepthTolM);

    // The drawn image: lit pixels at the start and at the crosshair's four arm ends.
    core::Image img;
    DrawReticle(g, config, &img);
    auto lit_near = [&](const Eigen::Vector2d& p) {
      for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
          const int px = static_cast<int>(std::lround(p.x())) + x;
          const int py = static_cast<int>(std::lround(p.y())) + y;
          if (px < 0 || py < 0 || px >= kSize || py >= kSize) continue;
          const uint8_t* q = img.Pixel(px, py);
          if (q[0] | q[1] | q[2]) return true;
        }
      }
      return false;
    };
    EXPECT_TRUE(lit_near(g.start_px));
    for (const Eigen::Vector2d& arm :
         {Eigen::Vector2d(config.crosshair_px, 0), Eigen::Vector2d(-config.crosshair_px, 0),
          Eigen::Vector2d(0, config.crosshair_px), Eigen::Vector2d(0, -config.crosshair_px)}) {
      EXPECT_TRUE(lit_near(g.end_px + arm));
    }
  }
}

TEST(ReticleTest, ColourFollowsGripperOpening) {
  const core::Camera cam = SceneCamera();
  const std::vector<float> depth = PlaneDepth(cam, 0.0);
  const core::Pose X = TcpPointingDown({0.5, 0.0, 0.3});
  ReticleCueConfig config;
  const ReticleGeometry open = ComputeReticleGeometry(cam, X, depth, 1.0, config);
  const ReticleGeometry closed = ComputeReticleGeometry(cam, X, depth, 0.0, config);
  const ReticleGeometry half = ComputeReticleGeometry(cam, X, depth, 0.5, config);
  EXPECT_EQ(open.rgb, config.open_rgb);
  EXPECT_EQ(closed.rgb, config.closed_rgb);
  EXPECT_EQ(half.rgb, (Rgb{128, 128, 0}));
  core::Image img;
  DrawReticle(closed, config, &img);
  const uint8_t* p = img.Pixel(static_cast<int>(std::lround(closed.start_px.x())),
                               static_cast<int>(std::lround(closed.start_px.y())));
  EXPECT_EQ(p[0], 255);
  EXPECT_EQ(p[1], 0);
}

TEST(ReticleTest, NoSurfaceInRangeMeansNoCrosshair) {
  const core::Camera cam = SceneCamera();
  const std::vector<float> depth(kSize * kSize, 0.0f);  // background everywhere
  ReticleCueConfig config;
  config.max_range_m = 0.2;
  const ReticleGeometry g =
      ComputeReticleGeometry(cam, TcpPointingDown({0.5, 0.0, 0.3}), depth, 1.0, config);
  EXPECT_FALSE(g.hit);
  EXPECT_NEAR(g.range_m, 0.2, 1e-12);
  EXPECT_THROW(
      ComputeReticleGeometry(cam, core::Pose::Identity(), std::vector<float>(3), 1.0, config),
      InputError);
}

}  // namespace
}  // namespace axisbench::cue
