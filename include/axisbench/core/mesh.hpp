#pragma once
// Triangle meshes and OBJ/STL loading, shared by the renderer (drawing) and the simulator
// (convex-hull collision). Positions in the mesh's local frame, metres; triangles wind
// counter-clockwise seen from outside.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace axisbench::core {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // unit, one per position
  std::vector<uint32_t> indices;         // three per triangle

  size_t num_triangles() const { return indices.size() / 3; }
  uint32_t AddVertex(const Eigen::Vector3d& position, const Eigen::Vector3d& normal);
  void AddTriangle(uint32_t a, uint32_t b, uint32_t c);
};

// Reads a Wavefront OBJ (v, vn, f; polygons fanned into triangles; negative indices; other
// statements ignored) or an STL (binary or ASCII) file, chosen by the extension (.obj, .stl,
// any case), and scales positions by `scale` per axis. Normals come from the OBJ's vn where
// every face gives them, else from the faces (flat shading). Throws InputError naming the file
// (and the line for OBJ and ASCII STL) if it is missing, unreadable, malformed or empty.
TriangleMesh LoadMesh(const std::filesystem::path& path,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace axisbench::core
