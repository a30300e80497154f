#include "axisbench/cue/axis_cue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/core/rng.hpp"
#include "cue/arrow_measure.hpp"

namespace axisbench::cue {
namespace {

using core::Camera;
using Eigen::Vector2d;
using Eigen::Vector3d;
using testing::AngleDeg;
using testing::MeasureArrow;
using testing::MeasuredArrow;

constexpr double kDirectionTolDeg = 3.0;  // drawn vs analytic arrow direction, degrees
constexpr double kStartTolPx = 1.0;       // drawn arrow start vs o, pixels
constexpr double kLengthTolPx = 1.5;      // drawn vs configured arrow length, pixels
constexpr double kGeometryTol = 1e-9;     // pure arithmetic, pixels

Camera MakeCamera(const Vector3d& target, double distance, double az_deg, double el_deg,
                  double fovy_deg = 50.0, int size = 256) {
  Camera c;
  c.intrinsics = core::Intrinsics::FromVerticalFov(fovy_deg, size, size);
  c.X_WC = core::OrbitCamera(target, distance, az_deg, el_deg);
  return c;
}

Vector2d AnalyticDirection(const Camera& c, const Vector3d& p, int k, double epsilon) {
  return (*c.Project(p + epsilon * Vector3d::Unit(k)) - *c.Project(p)).normalized();
}

// The drawn arrow starts at o (its round cap reaches half the thickness behind it) and lies
// on a line through o.
void ExpectStartsAt(const MeasuredArrow& m, const AxisCueConfig& config) {
  const double half_thickness = 0.5 * config.thickness_px;
  EXPECT_LE(std::abs(m.start + half_thickness), kStartTolPx) << "start " << m.start;
  EXPECT_LE(m.offset, kStartTolPx) << "line misses the origin by " << m.offset << " px";
}

TEST(AxisCueTest, DrawnArrowsMatchAnalyticDirectionsAndStartAtTcp) {
  const AxisCueConfig config;  // eef anchor, normalised, concat
  const double margin = config.length_px + config.tip_px + 4.0;
  core::Rng rng(2024);
  int poses = 0, arrows = 0;
  while (poses < 100) {
    const Vector3d target(rng.Uniform(0.3, 0.8), rng.Uniform(-0.3, 0.3), rng.Uniform(0.0, 0.2));
    const Camera cam = MakeCamera(target, rng.Uniform(0.4, 1.5), rng.Uniform(-180, 180),
                                  rng.Uniform(5, 80), rng.Uniform(40, 70));
    const Vector3d p_tcp = target + Vector3d(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15),
                                             rng.Uniform(-0.05, 0.2));
    const auto o = cam.Project(p_tcp);
    if (!o || o->minCoeff() < margin || o->maxCoeff() > 256 - margin) continue;
    ++poses;
    SCOPED_TRACE("pose " + std::to_string(poses));
    const AxisCueResult cue = MakeAxisCue(cam, p_tcp, config);
    ASSERT_EQ(cue.image.width, 256);
    EXPECT_FALSE(cue.geometry.tcp_behind_camera);
    EXPECT_TRUE(cue.geometry.origin_in_image);
    for (int k = 0; k < 3; ++k) {
      const AxisArrow& a = cue.geometry.axes[k];
      const MeasuredArrow m = MeasureArrow(cue.image, k, *o);
      if (a.status != AxisStatus::kDrawn) {
        EXPECT_EQ(a.status, AxisStatus::kAlongViewRay);
        EXPECT_EQ(m.count, 0);
        continue;
      }
      ++arrows;
      const Vector2d expected = AnalyticDirection(cam, p_tcp, k, config.epsilon_m);
      EXPECT_LE(AngleDeg(m.direction, expected), kDirectionTolDeg) << "axis " << k;
      ExpectStartsAt(m, config);
      EXPECT_NEAR(m.end, config.length_px, kLengthTolPx + 0.5 * config.thickness_px);
    }
  }
  EXPECT_GE(arrows, 290);  // nearly every axis is drawn in these views
}

TEST(AxisCueTest, ChannelsHoldOnlyTheirAxis) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 30, 35);
  const AxisCueResult cue = MakeAxisCue(cam, {0.5, 0.0, 0.1}, {});
  int lit[3] = {0, 0, 0};
  for (size_t i = 0; i < cue.image.data.size(); ++i) {
    const uint8_t v = cue.image.data[i];
    EXPECT_TRUE(v == 0 || v == 255);  // 8-connected lines: no anti-aliasing levels
    lit[i % 3] += v != 0;
  }
  for (int k = 0; k < 3; ++k) EXPECT_GT(lit[k], 40) << "channel " << k;
  // +x points away from the robot toward this camera's side, +z up the image.
  EXPECT_LT(cue.geometry.axes[2].direction.y(), 0.0);
}

TEST(AxisCueTest, CenterAnchorStartsAtImageCentreWithTcpDirections) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, -25, 40);
  const Vector3d p_tcp(0.6, 0.1, 0.15);
  AxisCueConfig eef, center;
  center.anchor = CueAnchor::kCenter;
  const AxisCueResult a = MakeAxisCue(cam, p_tcp, eef);
  const AxisCueResult b = MakeAxisCue(cam, p_tcp, center);
  const Vector2d centre(127.5, 127.5);
  EXPECT_TRUE(b.geometry.origin_px.isApprox(centre));
  ASSERT_GT((a.geometry.origin_px - centre).norm(), 10.0);  // the variants really differ
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(b.geometry.axes[k].status, AxisStatus::kDrawn);
    const MeasuredArrow m = MeasureArrow(b.image, k, centre);
    ExpectStartsAt(m, center);
    EXPECT_LE(AngleDeg(m.direction, a.geometry.axes[k].direction), kDirectionTolDeg);
  }
}

TEST(AxisCueTest, UnnormalizedLengthsAreProportionalToProjectedDisplacement) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.7, 50, 30);
  const Vector3d p_tcp(0.5, 0.0, 0.1);
  AxisCueConfig config;
  config.normalize = false;
  config.metres_per_arrow = 0.15;
  const AxisCueResult cue = MakeAxisCue(cam, p_tcp, config);
  for (int k = 0; k < 3; ++k) {
    const AxisArrow& a = cue.geometry.axes[k];
    ASSERT_EQ(a.status, AxisStatus::kDrawn);
    EXPECT_NEAR(a.length_px, a.projected_px / config.epsilon_m * config.metres_per_arrow,
                kGeometryTol);
    const MeasuredArrow m = MeasureArrow(cue.image, k, cue.geometry.origin_px);
    EXPECT_NEAR(m.end, a.length_px, kLengthTolPx + 0.5 * config.thickness_px) << "axis " << k;
  }
  // Different axes foreshorten differently, so their lengths differ, in the same ratio as
  // their projected displacements.
  const auto& axes = cue.geometry.axes;
  auto by_length = [](const AxisArrow& a, const AxisArrow& b) { return a.length_px < b.length_px; };
  const AxisArrow& shortest = *std::min_element(axes.begin(), axes.end(), by_length);
  const AxisArrow& longest = *std::max_element(axes.begin(), axes.end(), by_length);
  EXPECT_GT(longest.length_px - shortest.length_px, 5.0);
  EXPECT_NEAR(longest.length_px / shortest.length_px, longest.projected_px / shortest.projected_px,
              kGeometryTol);
}

TEST(AxisCueTest, OverlayIsRgbWithArrowsWhereTheCueIsNonzero) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 10, 30);
  core::Image rgb(256, 256);
  core::Rng rng(5);
  for (auto& b : rgb.data) b = static_cast<uint8_t>(rng.UniformInt(0, 255));
  AxisCueConfig overlay;
  overlay.inject = CueInject::kOverlay;
  const AxisCueResult cue = MakeAxisCue(cam, {0.5, 0.05, 0.12}, AxisCueConfig{});
  const AxisCueResult over = MakeAxisCue(cam, {0.5, 0.05, 0.12}, overlay, &rgb);
  int arrow_pixels = 0;
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      const uint8_t* c = cue.image.Pixel(x, y);
      const bool on = c[0] | c[1] | c[2];
      const uint8_t* expected = on ? c : rgb.Pixel(x, y);
      const uint8_t* got = over.image.Pixel(x, y);
      ASSERT_TRUE(got[0] == expected[0] && got[1] == expected[1] && got[2] == expected[2])
          << "pixel " << x << "," << y;
      arrow_pixels += on;
    }
  }
  EXPECT_GT(arrow_pixels, 100);
  EXPECT_THROW(MakeAxisCue(cam, {0.5, 0, 0.1}, overlay), InputError);  // no RGB given
  core::Image small(10, 10);
  EXPECT_THROW(MakeAxisCue(cam, {0.5, 0, 0.1}, overlay, &small), InputError);
}

TEST(AxisCueTest, TcpBehindCameraGivesEmptyCueAndFlag) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 0, 30);
  const Vector3d behind = cam.X_WC * Vector3d(0.0, 0.0, -0.2);
  const AxisCueResult cue = MakeAxisCue(cam, behind, {});
  EXPECT_TRUE(cue.geometry.tcp_behind_camera);
  EXPECT_EQ(cue.image.width, 256);
  EXPECT_EQ(cue.image.height, 256);
  for (uint8_t v : cue.image.data) ASSERT_EQ(v, 0);
  for (const AxisArrow& a : cue.geometry.axes) EXPECT_EQ(a.status, AxisStatus::kTcpBehindCamera);
  // Overlay: the RGB comes through unchanged.
  core::Image rgb(256, 256);
  std::fill(rgb.data.begin(), rgb.data.end(), uint8_t{77});
  AxisCueConfig overlay;
  overlay.inject = CueInject::kOverlay;
  EXPECT_TRUE(MakeAxisCue(cam, behind, overlay, &rgb).image == rgb);
}

TEST(AxisCueTest, AxisAlongViewRayIsOmitted) {
  Camera cam;
  cam.intrinsics = core::Intrinsics::FromVerticalFov(60.0, 256, 256);
  const Vector3d p_tcp(0.5, 0.0, 0.1);
  cam.X_WC = core::LookAt(p_tcp + Vector3d(0, 0, 0.4), p_tcp, Vector3d::UnitX());  // straight down
  const AxisCueResult cue = MakeAxisCue(cam, p_tcp, {});
  EXPECT_EQ(cue.geometry.axes[0].status, AxisStatus::kDrawn);
  EXPECT_EQ(cue.geometry.axes[1].status, AxisStatus::kDrawn);
  EXPECT_EQ(cue.geometry.axes[2].status, AxisStatus::kAlongViewRay);
  EXPECT_EQ(MeasureArrow(cue.image, 2, cue.geometry.origin_px).count, 0);
  EXPECT_GT(MeasureArrow(cue.image, 0, cue.geometry.origin_px).count, 40);
  // Looking down with +x up the image: x points up, y (the robot's left) to the left.
  EXPECT_LE(AngleDeg(cue.geometry.axes[0].direction, Vector2d(0, -1)), kDirectionTolDeg);
  EXPECT_LE(AngleDeg(cue.geometry.axes[1].direction, Vector2d(-1, 0)), kDirectionTolDeg);
}

TEST(AxisCueTest, AxisEndBehindCameraIsOmitted) {
  Camera cam;
  cam.intrinsics = core::Intrinsics::FromVerticalFov(60.0, 256, 256);
  const Vector3d p_tcp(0.5, 0.0, 0.1);
  // 3 cm above the TCP looking down: p_tcp + 5 cm z is behind the camera.
  cam.X_WC = core::LookAt(p_tcp + Vector3d(0.001, 0, 0.03), p_tcp, Vector3d::UnitX());
  const AxisCueResult cue = MakeAxisCue(cam, p_tcp, {});
  EXPECT_EQ(cue.geometry.axes[2].status, AxisStatus::kEndBehindCamera);
  EXPECT_EQ(cue.geometry.axes[0].status, AxisStatus::kDrawn);
  EXPECT_EQ(MeasureArrow(cue.image, 2, cue.geometry.origin_px).count, 0);
}

TEST(AxisCueTest, OriginOutsideImageIsClipped) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 0, 30);
  // A TCP 10 px left of the image (arrows pointing right stay partly visible).
  const Vector3d p_near = cam.Unproject(-10.0, 128.0, 0.9);
  const AxisCueResult near = MakeAxisCue(cam, p_near, {});
  EXPECT_FALSE(near.geometry.origin_in_image);
  EXPECT_EQ(near.image.width, 256);
  EXPECT_EQ(near.image.height, 256);
  int lit = 0;
  for (uint8_t v : near.image.data) lit += v != 0;
  EXPECT_GT(lit, 0);
  // A TCP just in front of the camera plane projects millions of pixels away: nothing shows,
  // nothing breaks.
  const Vector3d p_far = cam.X_WC * Vector3d(0.3, 0.2, 1e-5);
  for (bool normalize : {true, false}) {
    AxisCueConfig config;
    config.normalize = normalize;
    const AxisCueResult far = MakeAxisCue(cam, p_far, config);
    EXPECT_FALSE(far.geometry.tcp_behind_camera);
    EXPECT_FALSE(far.geometry.origin_in_image);
    EXPECT_GT(far.geometry.origin_px.norm(), 1e6);
    EXPECT_EQ(far.image.data.size(), 256u * 256u * 3u);
  }
}

TEST(AxisCueTest, SameInputsSameBytes) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 12, 33);
  const AxisCueResult a = MakeAxisCue(cam, {0.52, 0.03, 0.11}, {});
  const AxisCueResult b = MakeAxisCue(cam, {0.52, 0.03, 0.11}, {});
  EXPECT_TRUE(a.image == b.image);
  // DrawCue reuses the output buffer.
  core::Image out;
  DrawCue(a.geometry, {}, nullptr, &out);
  const uint8_t* buffer = out.data.data();
  DrawCue(a.geometry, {}, nullptr, &out);
  EXPECT_EQ(out.data.data(), buffer);
  EXPECT_TRUE(out == a.image);
}

TEST(AxisCueTest, InvalidConfigThrows) {
  const Camera cam = MakeCamera({0.5, 0, 0.1}, 0.9, 0, 30);
  AxisCueConfig c;
  c.epsilon_m = 0.0;
  EXPECT_THROW(ComputeCueGeometry(cam, {0.5, 0, 0.1}, c), InputError);
  c = {};
  c.thickness_px = 0;
  EXPECT_THROW(ComputeCueGeometry(cam, {0.5, 0, 0.1}, c), InputError);
  c = {};
  c.length_px = -1;
  EXPECT_THROW(ComputeCueGeometry(cam, {0.5, 0, 0.1}, c), InputError);
}

}  // namespace
}  // namespace axisbench::cue
