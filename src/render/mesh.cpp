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

using Eigen::Vector3d;
using Eigen::Vector3f;

void AddTriangle(TriangleMesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

uint32_t AddVertex(TriangleMesh& m, const Vector3d& p, const Vector3d& n) {
  m.positions.push_back(p.cast<float>());
  m.normals.push_back(n.cast<float>());
  return static_cast<uint32_t>(m.positions.size() - 1);
}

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
      AddVertex(m, radius * n + Vector3d(0, 0, z_offset[i]), n);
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
      if (!bottom_is_pole) AddTriangle(m, a, b, c);
      if (!top_is_pole) AddTriangle(m, a, c, d);
    }
  }
  return m;
}

int AtLeast(int value, int minimum) { return std::max(value, minimum); }

[[noreturn]] void BadFile(const std::filesystem::path& path, const std::string& what,
                          int line = 0) {
  throw InputError(path.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

// Flat-shaded mesh from a triangle soup (three positions per triangle). Degenerate triangles
// (zero area) are dropped.
TriangleMesh FlatMesh(const std::vector<Vector3d>& soup) {
  TriangleMesh m;
  for (size_t t = 0; t + 2 < soup.size(); t += 3) {
    const Vector3d n = (soup[t + 1] - soup[t]).cross(soup[t + 2] - soup[t]);
    if (!(n.norm() > 0.0)) continue;
    const Vector3d u = n.normalized();
    const uint32_t a = AddVertex(m, soup[t], u);
    const uint32_t b = AddVertex(m, soup[t + 1], u);
    const uint32_t c = AddVertex(m, soup[t + 2], u);
    AddTriangle(m, a, b, c);
  }
  return m;
}

bool FiniteAll(const Vector3d& v) { return v.allFinite(); }

TriangleMesh LoadObj(const std::filesystem::path& path, const Vector3d& scale) {
  std::ifstream in(path);
  if (!in) BadFile(path, "cannot open mesh file");
  std::vector<Vector3d> positions, normals;
  struct Corner {
    long v;
    long n;  // -1 when the face gives no normal
  };
  std::vector<Corner> corners;  // three per triangle
  std::string line;
  int line_no = 0;
  auto resolve = [&](long idx, size_t count, const char* what) -> long {
    // OBJ indices are 1-based; negative ones count back from the latest element.
    const long r = idx > 0 ? idx - 1 : static_cast<long>(count) + idx;
    if (idx == 0 || r < 0 || r >= static_cast<long>(count)) {
      BadFile(path, std::string(what) + " index " + std::to_string(idx) + " out of range", line_no);
    }
    return r;
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag) || tag[0] == '#') continue;
    if (tag == "v" || tag == "vn") {
      Vector3d p;
      if (!(s >> p.x() >> p.y() >> p.z()) || !FiniteAll(p)) {
        BadFile(path, "expected three numbers after '" + tag + "'", line_no);
      }
      (tag == "v" ? positions : normals).push_back(p);
    } else if (tag == "f") {
      std::vector<Corner> face;
      std::string tok;
      while (s >> tok) {
        Corner c{-1, -1};
        const size_t s1 = tok.find('/');
        try {
          size_t used = 0;
          c.v = resolve(std::stol(tok.substr(0, s1), &used), positions.size(), "vertex");
          if (s1 != std::string::npos) {
            const size_t s2 = tok.find('/', s1 + 1);
            if (s2 != std::string::npos && s2 + 1 < tok.size()) {
              c.n = resolve(std::stol(tok.substr(s2 + 1)), normals.size(), "normal");
            }
          }
        } catch (const std::logic_error&) {  // std::stol: not a number
          BadFile(path, "bad face element '" + tok + "'", line_no);
        }
        face.push_back(c);
      }
      if (face.size() < 3) BadFile(path, "a face needs at least three vertices", line_no);
      for (size_t k = 1; k + 1 < face.size(); ++k) {
        corners.insert(corners.end(), {face[0], face[k], face[k + 1]});
      }
    }
  }
  if (in.bad()) BadFile(path, "read error");
  if (corners.empty()) BadFile(path, "mesh has no faces");

  const Vector3d inv_scale = scale.cwiseInverse();
  const bool all_normals =
      std::all_of(corners.begin(), corners.end(), [](const Corner& c) { return c.n >= 0; });
  if (!all_normals) {
    std::vector<Vector3d> soup;
    soup.reserve(corners.size());
    for (const Corner& c : corners) soup.push_back(positions[c.v].cwiseProduct(scale));
    return FlatMesh(soup);
  }
  TriangleMesh m;
  std::unordered_map<uint64_t, uint32_t> index_of;
  for (const Corner& c : corners) {
    const uint64_t key = (static_cast<uint64_t>(c.v) << 32) | static_cast<uint64_t>(c.n);
    auto [it, inserted] = index_of.try_emplace(key, 0);
    if (inserted) {
      Vector3d n = normals[c.n].cwiseProduct(inv_scale);  // normals transform by S^-1
      n = n.norm() > 0.0 ? n.normalized() : Vector3d::UnitZ();
      it->second = AddVertex(m, positions[c.v].cwiseProduct(scale), n);
    }
    m.indices.push_back(it->second);
  }
  return m;
}

TriangleMesh LoadStl(const std::filesystem::path& path, const Vector3d& scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) BadFile(path, "cannot open mesh file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) BadFile(path, "read error");
  std::vector<Vector3d> soup;

  constexpr size_t kHeader = 80, kRecord = 50;
  uint32_t count = 0;
  if (bytes.size() >= kHeader + 4) std::memcpy(&count, bytes.data() + kHeader, 4);
  // A binary file's size is fixed by its triangle count; ASCII ones may also start "solid".
  const bool binary =
      bytes.size() >= kHeader + 4 && bytes.size() == kHeader + 4 + kRecord * size_t{count};
  if (binary) {
    for (uint32_t t = 0; t < count; ++t) {
      const char* rec = bytes.data() + kHeader + 4 + kRecord * t + 12;  // skip the normal
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, rec + 12 * k, 12);
        const Vector3d p(xyz[0], xyz[1], xyz[2]);
        if (!FiniteAll(p)) BadFile(path, "non-finite vertex in triangle " + std::to_string(t));
        soup.push_back(p.cwiseProduct(scale));
      }
    }
  } else {
    std::istringstream text(bytes);
    std::string line;
    int line_no = 0;
    bool saw_solid = false;
    while (std::getline(text, line)) {
      ++line_no;
      std::istringstream s(line);
      std::string tag;
      if (!(s >> tag)) continue;
      if (tag == "solid") saw_solid = true;
      if (tag != "vertex") continue;
      Vector3d p;
      if (!(s >> p.x() >> p.y() >> p.z()) || !FiniteAll(p)) {
        BadFile(path, "expected three numbers after 'vertex'", line_no);
      }
      soup.push_back(p.cwiseProduct(scale));
    }
    if (!saw_solid) BadFile(path, "neither a binary STL (size mismatch) nor an ASCII STL");
    if (soup.size() % 3 != 0) BadFile(path, "vertex count is not a multiple of three");
  }
  TriangleMesh m = FlatMesh(soup);
  if (m.indices.empty()) BadFile(path, "mesh has no (non-degenerate) triangles");
  return m;
}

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
    const uint32_t a = AddVertex(m, c - t1 - t2, n);
    AddVertex(m, c + t1 - t2, n);
    AddVertex(m, c + t1 + t2, n);
    AddVertex(m, c - t1 + t2, n);
    AddTriangle(m, a, a + 1, a + 2);
    AddTriangle(m, a, a + 2, a + 3);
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
    AddVertex(m, radius * n - Vector3d(0, 0, hz), n);
    AddVertex(m, radius * n + Vector3d(0, 0, hz), n);
  }
  for (int j = 0; j < segments; ++j) {
    const auto b0 = static_cast<uint32_t>(2 * j), t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    AddTriangle(m, b0, b1, t1);
    AddTriangle(m, b0, t1, t0);
  }
  for (double side : {1.0, -1.0}) {  // caps
    const Vector3d n(0, 0, side);
    const uint32_t centre = AddVertex(m, n * hz, n);
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2.0 * M_PI * j / segments;
      AddVertex(m, Vector3d(radius * std::cos(phi), radius * std::sin(phi), side * hz), n);
    }
    for (int j = 0; j < segments; ++j) {
      const uint32_t r0 = centre + 1 + j, r1 = r0 + 1;
      if (side > 0) {
        AddTriangle(m, centre, r0, r1);
      } else {
        AddTriangle(m, centre, r1, r0);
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

TriangleMesh LoadMesh(const std::filesystem::path& path, const Vector3d& scale) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!std::filesystem::exists(path)) BadFile(path, "mesh file not found");
  if (!scale.allFinite() || scale.cwiseAbs().minCoeff() <= 0.0) {
    std::ostringstream s;
    s << "mesh scale must be finite and non-zero, got " << scale.transpose();
    BadFile(path, s.str());
  }
  if (ext == ".obj") return LoadObj(path, scale);
  if (ext == ".stl") return LoadStl(path, scale);
  BadFile(path, "unsupported mesh format '" + ext + "' (expected .obj or .stl)");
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
      return LoadMesh(shape.mesh_path, shape.mesh_scale);
  }
  throw InternalError("MeshOfShape: unknown shape kind");
}

}  // namespace axisbench::render
