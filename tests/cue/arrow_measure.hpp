#pragma once
// Measures drawn arrows from cue pixels alone: one channel's mask, its principal axis and
// extent, and where several arrows' lines meet.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "axisbench/core/image.hpp"

namespace axisbench::cue::testing {

struct MeasuredArrow {
  int count = 0;                                        // lit pixels
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();   // (u, v) pixels
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // principal axis, away from origin
  double start = 0.0;   // min of (p - origin) . direction over lit pixels, pixels
  double end = 0.0;     // max of the same
  double offset = 0.0;  // distance of the origin from the principal line, pixels
};

// The arrow in channel `c` of `image` (pixels with a nonzero value), measured relative to
// `origin`.
inline MeasuredArrow MeasureArrow(const core::Image& image, int c, const Eigen::Vector2d& origin) {
  MeasuredArrow m;
  std::vector<Eigen::Vector2d> pts;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (image.Pixel(x, y)[c] != 0) pts.emplace_back(x, y);
    }
  }
  m.count = static_cast<int>(pts.size());
  if (pts.empty()) return m;
  for (const auto& p : pts) m.centroid += p;
  m.centroid /= m.count;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) cov += (p - m.centroid) * (p - m.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  m.direction = eig.eigenvectors().col(1);  // largest eigenvalue
  if ((m.centroid - origin).dot(m.direction) < 0) m.direction = -m.direction;
  m.start = 1e300;
  m.end = -1e300;
  for (const auto& p : pts) {
    const double t = (p - origin).dot(m.direction);
    m.start = std::min(m.start, t);
    m.end = std::max(m.end, t);
  }
  const Eigen::Vector2d normal(-m.direction.y(), m.direction.x());
  m.offset = std::abs((origin - m.centroid).dot(normal));
  return m;
}

// Least-squares meeting point of the arrows' principal lines.
inline Eigen::Vector2d Intersection(const std::vector<MeasuredArrow>& arrows) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (const MeasuredArrow& a : arrows) {
    const Eigen::Vector2d n(-a.direction.y(), a.direction.x());
    A += n * n.transpose();
    b += n * n.dot(a.centroid);
  }
  return A.ldlt().solve(b);
}

inline double AngleDeg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace axisbench::cue::testing
