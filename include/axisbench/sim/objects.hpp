#pragma once
// Task objects: plain specifications and their decomposition into primitive pieces.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/se3.hpp"
#include "axisbench/core/visual.hpp"

namespace axisbench::sim {

enum class ObjectShape { kBox, kCylinder, kSphere, kBowl, kPlate, kPot, kLid, kBasket, kMoka };

// Parses "box", "cylinder", "sphere", "bowl", "plate", "pot", "lid", "basket", "moka"; throws
// InputError naming `where`.
ObjectShape ParseObjectShape(const std::string& name, const std::string& where);
const char* ObjectShapeName(ObjectShape shape);

// Wall and floor thickness of a basket, m.
inline constexpr double kBasketWall = 0.006;
// How far a pot's handles stick out of its wall, m.
inline constexpr double kPotHandleLength = 0.04;
inline constexpr double kPotHandleHeightBelowRim = 0.015;  // m, handle centre below the rim
// A lid's knob: radius and height as fractions of the lid's radius.
inline constexpr double kLidKnobRadiusFraction = 0.15;
inline constexpr double kLidKnobHeightFraction = 0.35;

struct ObjectSpec {
  std::string name;
  ObjectShape shape = ObjectShape::kBox;
  // box: full extents (x, y, z); cylinder: (radius, -, height); sphere: (radius, -, -);
  // bowl: (outer radius, wall thickness, height); plate: (radius, -, thickness);
  // pot: (outer radius, wall thickness, height), two side handles along body x (40 x 20 x 12 mm,
  // 15 mm below the rim);
  // lid: (radius, -, disc thickness), a knob on top; basket: (outer x, outer y, height), walls
  // and floor kBasketWall thick; moka: (base radius, -, height), a stepped cylinder with a
  // handle along body +x. Metres.
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.04);
  double mass = 0.1;               // kg
  double friction = 0.8;           // Coulomb coefficient
  double rolling_friction = 0.0;   // m
  double spinning_friction = 0.001;  // m
  double restitution = 0.0;
  Eigen::Vector4f rgba = Eigen::Vector4f(0.8f, 0.3f, 0.2f, 1.0f);
  bool fixed = false;              // static (infinite mass), e.g. a target plate
  // Rests on its side (cylinder, pot, lid, moka: round shapes): body z horizontal, along the
  // world -y axis turned by its placement's yaw, the axis at size.x() (the radius) above the
  // table.
  bool on_side = false;
  // Where it stands is not part of the spec: each episode places it (PlanarPose, Placement).
};

// Where one episode puts a thing on the table top: its body frame's world (x, y) and its yaw
// about +z. The height follows from the thing (resting on the table, or a fixed offset).
struct PlanarPose {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // m, world frame
  double yaw = 0.0;                              // rad about +z
};

// One convex primitive of an object, in the object's body frame (origin at its centre of mass).
struct ObjectPiece {
  core::ShapeKind kind = core::ShapeKind::kBox;  // box, cylinder (axis z) or sphere
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // as core::VisualShape::size
  core::Pose X_OP = core::Pose::Identity();
};

struct ObjectGeometry {
  std::vector<ObjectPiece> pieces;
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();  // kg m^2, principal, at the COM
  double com_height = 0.0;  // height of the COM above the object's lowest point, m
};

// The pieces, mass properties and resting height of an object. A bowl is a disc base and a
// ring of wall slabs; a plate is a thin cylinder; a pot a full-size bottom disc, a ring of wall
// slabs and two handle bars; a lid a disc and a knob cylinder; a basket a floor and four wall
// boxes; a moka pot two stacked cylinders (the upper narrower), a top knob and a handle bar. Throws InputError naming the object for
// non-positive sizes or masses.
ObjectGeometry BuildObjectGeometry(const ObjectSpec& spec);

// World pose of the object's body frame when resting at `pose` on a table top at height
// `table_top_z` (upright, or on its side with `on_side`).
core::Pose RestingPose(const ObjectSpec& spec, const ObjectGeometry& geometry,
                       const PlanarPose& pose, double table_top_z);

}  // namespace axisbench::sim
