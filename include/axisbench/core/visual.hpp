#pragma once
// The plain visual snapshot that sim hands to render: shapes with colours (loaded once per
// world) and their world poses (per frame). No physics-engine type appears here.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/se3.hpp"

namespace axisbench::core {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule, kMesh };

struct VisualShape {
  ShapeKind kind = ShapeKind::kBox;
  // Box: full extents along local x, y, z. Cylinder and capsule: (radius, radius, length),
  // axis along local z, centred at the origin (capsule length excludes the caps).
  // Sphere: (radius, radius, radius). Mesh: unused.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::string mesh_path;  // kMesh: absolute path of an OBJ or STL file
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  Eigen::Vector4f rgba = Eigen::Vector4f(0.7f, 0.7f, 0.7f, 1.0f);
  // Segmentation id of the body the shape belongs to; 0 is the background.
  int segment_id = 0;
  std::string name;  // e.g. "robot/wrist_3_link" or "bowl", for debugging and masks
};

// Shapes of a world, fixed for its lifetime (the renderer may cache meshes by index).
struct VisualModel {
  std::vector<VisualShape> shapes;
};

// Pose of each shape of a VisualModel in the world frame, same order and size.
struct VisualFrame {
  std::vector<Pose> X_WS;
};

}  // namespace axisbench::core
