#include "axisbench/core/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include "axisbench/core/error.hpp"
#include "common/mesh_measure.hpp"

namespace axisbench::core {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;
using testing::ClosedAndConsistent;
using testing::SignedVolume;

constexpr double kUnitTol = 1e-5;  // float normals and positions, unitless or metres

class MeshFileTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& bytes) {
    const auto path = std::filesystem::temp_directory_path() / ("axisbench_mesh_" + name);
    std::ofstream(path, std::ios::binary) << bytes;
    written_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& p : written_) std::filesystem::remove(p);
  }
  std::vector<std::filesystem::path> written_;
};

// A tetrahedron wound outward: as OBJ (with and without normals) and STL (ASCII, binary).
constexpr const char* kTetraVertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
constexpr const char* kTetraFaces = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const Vector3d kTetra[4][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},
                               {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},
                               {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                               {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

TEST_F(MeshFileTest, LoadsObjWithFlatNormalsAndScale) {
  const auto path = Write("tetra.obj", std::string("# tetrahedron\no tetra\n") + kTetraVertices +
                                           "vt 0 0\ns off\n" + kTetraFaces);
  const TriangleMesh m = LoadMesh(path, {2.0, 3.0, 4.0});
  ASSERT_EQ(m.num_triangles(), 4u);
  EXPECT_NEAR(SignedVolume(m), 2.0 * 3.0 * 4.0 / 6.0, kUnitTol);
  EXPECT_TRUE(ClosedAndConsistent(m));
  // Face 1 3 2 lies in z = 0 and faces -z.
  EXPECT_NEAR(m.normals[m.indices[0]].z(), -1.0, kUnitTol);
}

TEST_F(MeshFileTest, LoadsObjWithVertexNormalsQuadsAndNegativeIndices) {
  const auto path = Write("quad.obj",
                          "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                          "f -4//-1 -3//-1 -2//-1 -1//-1\n");
  const TriangleMesh m = LoadMesh(path);
  ASSERT_EQ(m.num_triangles(), 2u);
  EXPECT_EQ(m.positions.size(), 4u);  // corners shared: same position and normal
  for (const Vector3f& n : m.normals) EXPECT_NEAR(n.z(), 1.0, kUnitTol);
}

TEST_F(MeshFileTest, LoadsAsciiAndBinaryStl) {
  std::string ascii = "solid tetra\n";
  for (const auto& tri : kTetra) {
    ascii += "  facet normal 0 0 0\n    outer loop\n";
    for (const Vector3d& p : tri) {
      ascii += "      vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
               std::to_string(p.z()) + "\n";
    }
    ascii += "    endloop\n  endfacet\n";
  }
  ascii += "endsolid tetra\n";
  const TriangleMesh a = LoadMesh(Write("tetra.stl", ascii), {0.5, 0.5, 0.5});
  EXPECT_NEAR(SignedVolume(a), 0.125 / 6.0, kUnitTol);

  // Binary, with a header that starts with "solid" as some exporters write.
  std::string binary(80, ' ');
  std::memcpy(binary.data(), "solid binary", 12);
  const uint32_t count = 4;
  binary.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& tri : kTetra) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) rec[3 + 3 * k + j] = static_cast<float>(tri[k][j]);
    }
    binary.append(reinterpret_cast<const char*>(rec), sizeof(rec));
    binary.append(2, '\0');
  }
  const TriangleMesh b = LoadMesh(Write("tetra_bin.STL", binary));
  ASSERT_EQ(b.num_triangles(), 4u);
  EXPECT_NEAR(SignedVolume(b), 1.0 / 6.0, kUnitTol);
  EXPECT_TRUE(ClosedAndConsistent(b));
}

std::string InputErrorOf(const std::filesystem::path& path) {
  try {
    LoadMesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(MeshFileTest, BadFilesThrowInputErrorNamingTheFile) {
  const auto missing = std::filesystem::temp_directory_path() / "axisbench_no_such_mesh.obj";
  EXPECT_NE(InputErrorOf(missing).find(missing.string() + ": mesh file not found"),
            std::string::npos);

  const auto bad_number = Write("bad.obj", "v 0 0 0\nv 1 zero 0\n");
  EXPECT_NE(InputErrorOf(bad_number).find(bad_number.string() + ":2: expected three numbers"),
            std::string::npos);

  const auto bad_index = Write("bad_index.obj", std::string(kTetraVertices) + "f 1 2 9\n");
  EXPECT_NE(InputErrorOf(bad_index).find(bad_index.string() + ":5: vertex index 9 out of range"),
            std::string::npos);

  const auto empty = Write("empty.obj", "# nothing\n");
  EXPECT_NE(InputErrorOf(empty).find("mesh has no faces"), std::string::npos);

  const auto garbage = Write("garbage.stl", "this is not an stl file at all");
  EXPECT_NE(InputErrorOf(garbage).find(garbage.string()), std::string::npos);

  const auto ply = Write("mesh.ply", "ply\n");
  EXPECT_NE(InputErrorOf(ply).find("unsupported mesh format '.ply'"), std::string::npos);
}

}  // namespace
}  // namespace axisbench::core
