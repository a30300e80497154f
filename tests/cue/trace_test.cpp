#include "axisbench/cue/trace.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {
namespace {

constexpr double kThroughTolPx = 1.0;  // a trace point vs the nearest lit pixel, pixels
constexpr double kClearPx = 6.0;       // no lit pixel this close to a point older than N
constexpr int kSize = 128;

core::Camera TopCamera() {
  core::Camera cam;
  cam.intrinsics = core::Intrinsics::FromVerticalFov(60.0, kSize, kSize);
  cam.X_WC = core::OrbitCamera({0.5, 0.0, 0.0}, 0.8, 0.0, 60.0);
  return cam;
}

double NearestLitPx(const core::Image& img, const Eigen::Vector2d& p, int radius) {
  double best = 1e9;
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      const int px = static_cast<int>(std::lround(p.x())) + x;
      const int py = static_cast<int>(std::lround(p.y())) + y;
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      const uint8_t* q = img.Pixel(px, py);
      if (q[0] | q[1] | q[2]) best = std::min(best, (Eigen::Vector2d(px, py) - p).norm());
    }
  }
  return best;
}

TEST(TraceTest, PassesThroughTheLastNProjectedTcpPositionsOnly) {
  const core::Camera cam = TopCamera();
  TraceCueConfig config;  // N = 10
  // 5 old points far to one side, then 10 along an arc elsewhere.
  std::vector<Eigen::Vector3d> history;
  for (int i = 0; i < 5; ++i) history.emplace_back(0.35, -0.15 + 0.01 * i, 0.05);
  for (int i = 0; i < 10; ++i) {
    const double a = 0.25 * i;
    history.emplace_back(0.55 + 0.08 * std::cos(a), 0.05 + 0.08 * std::sin(a), 0.1);
  }
  core::Image img;
  DrawTrace(cam, history, config, &img);
  const auto points = TracePoints(cam, history, config);
  ASSERT_EQ(points.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(points[i].has_value());
    EXPECT_LE((*points[i] - *cam.Project(history[5 + i])).norm(), 1e-12);
    EXPECT_LE(NearestLitPx(img, *points[i], 2), kThroughTolPx) << "point " << i;
  }
  for (int i = 0; i < 5; ++i) {
    EXPECT_GT(NearestLitPx(img, *cam.Project(history[i]), 6), kClearPx) << "old point " << i;
  }
  // Older fainter: the pixel at the newest point is brighter than at the oldest kept one.
  auto brightness = [&](const Eigen::Vector2d& p) {
    const uint8_t* q =
        img.Pixel(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    return q[0] + q[1] + q[2];
  };
  EXPECT_EQ(brightness(*points[9]), 255 + 255);
  EXPECT_LT(brightness(*points[1]), brightness(*points[8]));
}

TEST(TraceTest, OnePointIsADotAndEmptyHistoryThrows) {
  const core::Camera cam = TopCamera();
  const std::vector<Eigen::Vector3d> one = {{0.5, 0.0, 0.1}};
  core::Image img;
  DrawTrace(cam, one, {}, &img);
  EXPECT_LE(NearestLitPx(img, *cam.Project(one[0]), 2), kThroughTolPx);
  EXPECT_THROW(DrawTrace(cam, {}, {}, &img), InputError);
  TraceCueConfig bad;
  bad.length = 0;
  EXPECT_THROW(DrawTrace(cam, one, bad, &img), InputError);
}

}  // namespace
}  // namespace axisbench::cue
