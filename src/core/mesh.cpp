#include "axisbench/core/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>

#include "axisbench/core/error.hpp"

namespace axisbench::core {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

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
    const uint32_t a = m.AddVertex(soup[t], u);
    const uint32_t b = m.AddVertex(soup[t + 1], u);
    const uint32_t c = m.AddVertex(soup[t + 2], u);
    m.AddTriangle(a, b, c);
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
      it->second = m.AddVertex(positions[c.v].cwiseProduct(scale), n);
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

void TriangleMesh::AddTriangle(uint32_t a, uint32_t b, uint32_t c) {
  indices.insert(indices.end(), {a, b, c});
}

uint32_t TriangleMesh::AddVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  positions.push_back(p.cast<float>());
  normals.push_back(n.cast<float>());
  return static_cast<uint32_t>(positions.size() - 1);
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

}  // namespace axisbench::core
