#pragma once
// Geometric measures of triangle meshes for tests.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <tuple>

#include "axisbench/core/mesh.hpp"

namespace axisbench::testing {

// Signed volume by the divergence theorem: positive when triangles wind outward.
inline double SignedVolume(const core::TriangleMesh& m) {
  double v = 0.0;
  for (size_t t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.positions[m.indices[3 * t]].cast<double>();
    const Eigen::Vector3d b = m.positions[m.indices[3 * t + 1]].cast<double>();
    const Eigen::Vector3d c = m.positions[m.indices[3 * t + 2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

// Watertight and consistently wound: with vertices identified by position, every directed
// edge a->b is matched by exactly one b->a.
inline ::testing::AssertionResult ClosedAndConsistent(const core::TriangleMesh& m) {
  using Key = std::tuple<long, long, long>;
  auto key = [&](uint32_t i) {
    constexpr double kQuantum = 1e6;  // positions compared to a micrometre
    const Eigen::Vector3f& p = m.positions[i];
    return Key(std::lround(p.x() * kQuantum), std::lround(p.y() * kQuantum),
               std::lround(p.z() * kQuantum));
  };
  std::map<std::pair<Key, Key>, int> directed;
  for (size_t t = 0; t < m.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Key a = key(m.indices[3 * t + k]), b = key(m.indices[3 * t + (k + 1) % 3]);
      if (a == b) return ::testing::AssertionFailure() << "degenerate triangle " << t;
      ++directed[{a, b}];
    }
  }
  for (const auto& [edge, n] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    if (n != 1 || back == directed.end() || back->second != 1) {
      return ::testing::AssertionFailure() << "edge used " << n << " times, reverse "
                                           << (back == directed.end() ? 0 : back->second);
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace axisbench::testing
