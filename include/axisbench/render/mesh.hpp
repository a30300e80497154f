#pragma once
// Triangle meshes for the renderer: tessellated primitives and OBJ/STL loading. All in the
// shape's local frame, metres; triangles wind counter-clockwise seen from outside (the right-
// hand normal of (b - a) x (c - a) points out of a closed primitive).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "axisbench/core/visual.hpp"

namespace axisbench::render {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // unit, one per position
  std::vector<uint32_t> indices;         // three per triangle

  size_t num_triangles() const { return indices.size() / 3; }
};

// Resolution of tessellated primitives (more triangles cost rendering time on CPUs).
struct Tessellation {
  int segments = 24;  // around the axis of cylinders, capsules and spheres (longitude)
  int rings = 12;     // from pole to pole of spheres, both caps of a capsule together
};

// Box of full extents `size`, centred at the origin, 24 vertices (flat faces).
TriangleMesh MakeBox(const Eigen::Vector3d& size);
// Cylinder of `radius` and `length` along local z, centred, with flat caps.
TriangleMesh MakeCylinder(double radius, double length, const Tessellation& tess = {});
// UV sphere of `radius` centred at the origin.
TriangleMesh MakeSphere(double radius, const Tessellation& tess = {});
// Capsule: a cylinder of `radius`, `length` (without the caps) along z, with hemispherical caps.
TriangleMesh MakeCapsule(double radius, double length, const Tessellation& tess = {});

// Reads a Wavefront OBJ (v, vn, f; polygons fanned into triangles; negative indices; other
// statements ignored) or an STL (binary or ASCII) file, chosen by the extension (.obj, .stl,
// any case), and scales positions by `scale` per axis. Normals come from the OBJ's vn where
// every face gives them, else from the faces (flat shading). Throws InputError naming the file
// (and the line for OBJ and ASCII STL) if it is missing, unreadable, malformed or empty.
TriangleMesh LoadMesh(const std::filesystem::path& path,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

// The mesh of a visual shape: a tessellated primitive sized by `shape.size`, or the loaded
// and scaled mesh file. Throws InputError for a non-positive size or a bad mesh file.
TriangleMesh MeshOfShape(const core::VisualShape& shape, const Tessellation& tess = {});

}  // namespace axisbench::render
