#include "axisbench/render/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include "axisbench/core/error.hpp"
#include "common/mesh_measure.hpp"

namespace axisbench::render {
namespace {

using testing::ClosedAndConsistent;
using testing::SignedVolume;

using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kUnitTol = 1e-5;       // float normals and positions, unitless or metres
constexpr double kVolumeRelTol = 0.05;  // tessellated vs analytic volume, relative



// Each triangle's right-hand normal points away from the origin (convex, centred shapes), and
// vertex normals are unit and outward.
void ExpectOutward(const TriangleMesh& m) {
  ASSERT_EQ(m.positions.size(), m.normals.size());
  for (size_t t = 0; t < m.num_triangles(); ++t) {
    const Vector3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                   c = m.positions[m.indices[3 * t + 2]];
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3.0f), 0.0f) << "triangle " << t;
  }
  for (size_t i = 0; i < m.normals.size(); ++i) {
    EXPECT_NEAR(m.normals[i].norm(), 1.0, kUnitTol);
    EXPECT_GE(m.normals[i].dot(m.positions[i]), 0.0f);
  }
}

TEST(MeshTest, PrimitivesAreClosedOutwardAndSized) {
  const Tessellation tess{32, 16};
  const TriangleMesh box = MakeBox({0.1, 0.2, 0.3});
  EXPECT_TRUE(ClosedAndConsistent(box));
  ExpectOutward(box);
  EXPECT_NEAR(SignedVolume(box), 0.1 * 0.2 * 0.3, kUnitTol);
  EXPECT_EQ(box.num_triangles(), 12u);

  const TriangleMesh cyl = MakeCylinder(0.05, 0.2, tess);
  EXPECT_TRUE(ClosedAndConsistent(cyl));
  ExpectOutward(cyl);
  EXPECT_NEAR(SignedVolume(cyl), M_PI * 0.05 * 0.05 * 0.2, kVolumeRelTol * M_PI * 0.0005);

  const TriangleMesh sphere = MakeSphere(0.1, tess);
  EXPECT_TRUE(ClosedAndConsistent(sphere));
  ExpectOutward(sphere);
  const double sphere_volume = 4.0 / 3.0 * M_PI * 1e-3;
  EXPECT_NEAR(SignedVolume(sphere), sphere_volume, kVolumeRelTol * sphere_volume);
  for (const Vector3f& p : sphere.positions) EXPECT_NEAR(p.norm(), 0.1, kUnitTol);

  const TriangleMesh capsule = MakeCapsule(0.04, 0.1, tess);
  EXPECT_TRUE(ClosedAndConsistent(capsule));
  ExpectOutward(capsule);
  const double capsule_volume = M_PI * 0.04 * 0.04 * 0.1 + 4.0 / 3.0 * M_PI * std::pow(0.04, 3);
  EXPECT_NEAR(SignedVolume(capsule), capsule_volume, kVolumeRelTol * capsule_volume);
  float top = 0;
  for (const Vector3f& p : capsule.positions) top = std::max(top, p.z());
  EXPECT_NEAR(top, 0.05 + 0.04, kUnitTol);
}

TEST(MeshOfShapeTest, RejectsNonPositiveSizesNamingTheShape) {
  core::VisualShape s;
  s.kind = core::ShapeKind::kBox;
  s.size = Vector3d(0.1, 0.0, 0.1);
  s.name = "table/top";
  try {
    MeshOfShape(s);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("table/top"), std::string::npos);
  }
  s.kind = core::ShapeKind::kCapsule;
  s.size = Vector3d(0.05, 0.05, 0.0);  // a capsule of zero length is a sphere
  EXPECT_NO_THROW(MeshOfShape(s));
}

}  // namespace
}  // namespace axisbench::render
