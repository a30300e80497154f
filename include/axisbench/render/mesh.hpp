#pragma once
// Triangle meshes for the renderer: tessellated primitives (files load through core::LoadMesh). All in the
// shape's local frame, metres; triangles wind counter-clockwise seen from outside (the right-
// hand normal of (b - a) x (c - a) points out of a closed primitive).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "axisbench/core/mesh.hpp"
#include "axisbench/core/visual.hpp"

namespace axisbench::render {

using core::TriangleMesh;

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

// The mesh of a visual shape: a tessellated primitive sized by `shape.size`, or the loaded
// and scaled mesh file. Throws InputError for a non-positive size or a bad mesh file.
TriangleMesh MeshOfShape(const core::VisualShape& shape, const Tessellation& tess = {});

}  // namespace axisbench::render
