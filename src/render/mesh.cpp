#include "axisbench/render/mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>

#include "axisbench/core/error.hpp"

namespace axisbench::render {
namespace {

using core::TriangleMesh;

using Eigen::Vector3d;
using Eigen::Vector3f;

// A surface of revolution about z built from latitude rows of a sphere: row k has polar angle
// theta[k] (0 = +z pole) and is shifted along z by z_offset[k]. Consecutive rows are joined by
// a band of quads; at the poles the quads' degenerate halves are dropped.
TriangleMesh LatitudeRows(double radius, const std::vector<double>& theta,
                          const std::vector<double>& z_offset, int segments) {
  TriangleMesh m;
  const int rows = static_cast<int>(theta.size());
  const int cols = segments + 1;  // the seam is duplicated
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double phi = 2.0 * M_PI * j / segments;
      const Vector3d n(std::sin(theta[i]) * std::cos(phi), std::sin(theta[i]) * std::sin(phi),
                       std::cos(theta[i]));
      m.AddVertex(radius * n + Vector3d(0, 0, z_offset[i]), n);
    }
  }
  constexpr double kPoleEps = 1e-12;  // radians
  for (int i = 0; i + 1 < rows; ++i) {
    const bool top_is_pole = std::sin(theta[i]) < kPoleEps;
    const bool bottom_is_pole = std::sin(theta[i + 1]) < kPoleEps;
    for (int j = 0; j < segments; ++j) {
      const auto a = static_cast<uint32_t>(i * cols + j);
      const auto d = static_cast<uint32_t>(i * cols + j + 1);
      const auto b = static_cast<uint32_t>((i + 1) * cols + j);
      const auto c = static_cast<uint32_t>((i + 1) * cols + j + 1);
      if (!bottom_is_pole) m.AddTriangle(a, b, c);
      if (!top_is_pole) m.AddTriangle(a, c, d);
    }
  }
  return m;
}

int AtLeast(int value, int minimum) { return std::max(value, minimum); }

}  // namespace

TriangleMesh MakeBox(const Vector3d& size) {
  const Vector3d h = 0.5 * size;
  TriangleMesh m;
  // Per face: outward normal axis and sign, then tangents t1, t2 with t1 x t2 = normal.
  struct Face {
    int n, t1, t2;
    double sign;
  };
  const Face faces[] = {{0, 1, 2, 1},  {0, 2, 1, -1}, {1, 2, 0, 1},
                        {1, 0, 2, -1}, {2, 0, 1, 1},  {2, 1, 0, -1}};
  for (const Face& f : faces) {
    Vector3d n = Vector3d::Zero(), t1 = Vector3d::Zero(), t2 = Vector3d::Zero();
    n[f.n] = f.sign;
    t1[f.t1] = h[f.t1];
    t2[f.t2] = h[f.t2];
    const Vector3d c = n * h[f.n];
    const uint32_t a = m.AddVertex(c - t1 - t2, n);
    m.AddVertex(c + t1 - t2, n);
    m.AddVertex(c + t1 + t2, n);
    m.AddVertex(c - t1 + t2, n);
    m.AddTriangle(a, a + 1, a + 2);
    m.AddTriangle(a, a + 2, a + 3);
  }
  return m;
}

TriangleMesh MakeCylinder(double radius, double length, const Tessellation& tess) {
  const int segments = AtLeast(tess.segments, 3);
  TriangleMesh m;
  const double hz = 0.5 * length;
  for (int j = 0; j <= segments; ++j) {  // side: bottom and top rings
    const double phi = 2.0 * M_PI * j / segments;
    const Vector3d n(std::cos(phi), std::sin(phi), 0.0);
    m.AddVertex(radius * n - Vector3d(0, 0, hz), n);
    m.AddVertex(radius * n + Vector3d(0, 0, hz), n);
  }
  for (int j = 0; j < segments; ++j) {
    const auto b0 = static_cast<uint32_t>(2 * j), t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    m.AddTriangle(b0, b1, t1);
    m.AddTriangle(b0, t1, t0);
  }
  for (double side : {1.0, -1.0}) {  // caps
    const Vector3d n(0, 0, side);
    const uint32_t centre = m.AddVertex(n * hz, n);
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2.0 * M_PI * j / segments;
      m.AddVertex(Vector3d(radius * std::cos(phi), radius * std::sin(phi), side * hz), n);
    }
    for (int j = 0; j < segments; ++j) {
      const uint32_t r0 = centre + 1 + j, r1 = r0 + 1;
      if (side > 0) {
        m.AddTriangle(centre, r0, r1);
      } else {
        m.AddTriangle(centre, r1, r0);
      }
    }
  }
  return m;
}

TriangleMesh MakeSphere(double radius, const Tessellation& tess) {
  const int rings = AtLeast(tess.rings, 2);
  std::vector<double> theta, offset;
  for (int i = 0; i <= rings; ++i) {
    theta.push_back(M_PI * i / rings);
    offset.push_back(0.0);
  }
  return LatitudeRows(radius, theta, offset, AtLeast(tess.segments, 3));
}

TriangleMesh MakeCapsule(double radius, double length, const Tessellation& tess) {
  const int half = AtLeast(tess.rings / 2, 1);  // rings per cap
  std::vector<double> theta, offset;
  for (int i = 0; i <= half; ++i) {  // top cap down to its equator
    theta.push_back(0.5 * M_PI * i / half);
    offset.push_back(0.5 * length);
  }
  for (int i = 0; i <= half; ++i) {  // bottom cap from its equator; the band between is the side
    theta.push_back(0.5 * M_PI + 0.5 * M_PI * i / half);
    offset.push_back(-0.5 * length);
  }
  return LatitudeRows(radius, theta, offset, AtLeast(tess.segments, 3));
}

TriangleMesh MeshOfShape(const core::VisualShape& shape, const Tessellation& tess) {
  auto bad_size = [&]() {
    std::ostringstream s;
    s << "visual shape '" << shape.name << "': size must be positive, got "
      << shape.size.transpose();
    throw InputError(s.str());
  };
  const Vector3d& sz = shape.size;
  switch (shape.kind) {
    case core::ShapeKind::kBox:
      if (!(sz.minCoeff() > 0.0)) bad_size();
      return MakeBox(sz);
    case core::ShapeKind::kCylinder:
      if (!(sz.x() > 0.0 && sz.z() > 0.0)) bad_size();
      return MakeCylinder(sz.x(), sz.z(), tess);
    case core::ShapeKind::kSphere:
      if (!(sz.x() > 0.0)) bad_size();
      return MakeSphere(sz.x(), tess);
    case core::ShapeKind::kCapsule:
      if (!(sz.x() > 0.0 && sz.z() >= 0.0)) bad_size();
      return MakeCapsule(sz.x(), sz.z(), tess);
    case core::ShapeKind::kMesh:
      return core::LoadMesh(shape.mesh_path, shape.mesh_scale);
  }
  throw InternalError("MeshOfShape: unknown shape kind");
}

}  // namespace axisbench::render
