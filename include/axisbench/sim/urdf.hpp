#pragma once
// A robot description loaded from URDF (through urdfdom) into plain structs: the model that is
// loaded once and shared, independent of the physics engine.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/se3.hpp"
#include "axisbench/core/visual.hpp"

namespace axisbench::sim {

struct Geometry {
  core::ShapeKind kind = core::ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // as core::VisualShape::size
  std::string mesh_path;                           // absolute, for kMesh
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
};

struct VisualElement {
  Geometry geometry;
  core::Pose X_LG = core::Pose::Identity();  // geometry frame in the link frame
  Eigen::Vector4f rgba = Eigen::Vector4f(0.7f, 0.7f, 0.7f, 1.0f);
};

struct CollisionElement {
  Geometry geometry;
  core::Pose X_LG = core::Pose::Identity();
};

struct Inertial {
  double mass = 0.0;                             // kg
  core::Pose X_LI = core::Pose::Identity();      // inertial frame (centre of mass) in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, about the COM, in frame I
};

struct Link {
  std::string name;
  Inertial inertial;
  std::vector<VisualElement> visuals;
  std::vector<CollisionElement> collisions;
  int parent_joint = -1;  // index into RobotModel::joints, -1 for the root
};

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

struct Mimic {
  int joint = -1;  // index of the joint this one follows
  double multiplier = 1.0;
  double offset = 0.0;
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  core::Pose X_PJ = core::Pose::Identity();  // joint frame (= child link frame at q = 0) in parent
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame
  double lower = 0.0, upper = 0.0;  // rad or m; continuous joints: -inf, +inf
  double effort = 0.0;              // N m or N
  double velocity = 0.0;            // rad/s or m/s
  std::optional<Mimic> mimic;

  bool movable() const { return type != JointType::kFixed; }
};

struct RobotModel {
  std::string name;
  std::filesystem::path source;  // the URDF file
  std::vector<Link> links;       // links[0] is the root; parents come before children
  std::vector<Joint> joints;     // joints[i] has child link i + 1

  // Index of the named link or joint; throws InputError naming the model if absent.
  int LinkIndex(const std::string& name) const;
  int JointIndex(const std::string& name) const;
};

// Loads a URDF file. Mesh filenames resolve relative to the URDF's folder (package:// and
// file:// prefixes stripped). Throws InputError naming the file and the offending element for
// a missing file, malformed XML, an unknown joint type, a missing mesh, an inverted joint limit,
// a non-positive mass on a movable link, or a mimic of an unknown joint.
RobotModel LoadUrdf(const std::filesystem::path& path);

// How many times this process has loaded the URDF file at `path` with LoadUrdf (paths compared
// after lexical normalisation). For tests that check a model is parsed once per worker
// (WorldModel), not once per episode.
int UrdfParseCount(const std::filesystem::path& path);

// Same, from a string; `source` names it in errors and `base_dir` resolves mesh paths.
RobotModel ParseUrdf(const std::string& xml, const std::string& source,
                     const std::filesystem::path& base_dir);

}  // namespace axisbench::sim
