#include "draw.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace axisbench::cue::draw {

cv::Point Fixed(const Eigen::Vector2d& p) {
  constexpr double kFixedOne = 1 << kShift;
  return {static_cast<int>(std::lround(p.x() * kFixedOne)),
          static_cast<int>(std::lround(p.y() * kFixedOne))};
}

bool ClipSegment(Eigen::Vector2d& a, Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const double p = side == 0 ? -d[axis] : d[axis];
      const double q = side == 0 ? a[axis] - lo[axis] : hi[axis] - a[axis];
      if (p == 0.0) {
        if (q < 0.0) return false;
        continue;
      }
      const double t = q / p;
      if (p < 0.0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return false;
    }
  }
  const Eigen::Vector2d a0 = a;
  a = a0 + t0 * d;
  b = a0 + t1 * d;
  return true;
}

void Line(cv::Mat& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
          const cv::Scalar& colour, int thickness) {
  const double margin = thickness + 2.0;
  Eigen::Vector2d p = a, q = b;
  if (!ClipSegment(p, q, {-margin, -margin}, {image.cols - 1 + margin, image.rows - 1 + margin})) {
    return;
  }
  cv::line(image, Fixed(p), Fixed(q), colour, thickness, kLineType, kShift);
}

}  // namespace axisbench::cue::draw
