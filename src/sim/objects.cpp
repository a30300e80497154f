#include "axisbench/sim/objects.hpp"

#include <cmath>

#include "axisbench/core/error.hpp"

namespace axisbench::sim {
namespace {

constexpr int kBowlWallSlabs = 16;

struct MassPiece {
  ObjectPiece piece;
  double volume;
  Eigen::Matrix3d unit_inertia;  // per unit mass, about the piece centre, in the piece frame
};

MassPiece Box(const Eigen::Vector3d& e, const core::Pose& X) {
  const Eigen::Vector3d s = e.cwiseProduct(e);
  return {{core::ShapeKind::kBox, e, X},
          e.prod(),
          Eigen::Matrix3d(Eigen::Vector3d(s.y() + s.z(), s.x() + s.z(), s.x() + s.y()).asDiagonal()) / 12.0};
}

MassPiece Cylinder(double r, double h, const core::Pose& X) {
  const double side = (3 * r * r + h * h) / 12.0;
  return {{core::ShapeKind::kCylinder, Eigen::Vector3d(r, r, h), X},
          M_PI * r * r * h,
          Eigen::Matrix3d(Eigen::Vector3d(side, side, r * r / 2.0).asDiagonal())};
}

}  // namespace

ObjectShape ParseObjectShape(const std::string& name, const std::string& where) {
  if (name == "box") return ObjectShape::kBox;
  if (name == "cylinder") return ObjectShape::kCylinder;
  if (name == "sphere") return ObjectShape::kSphere;
  if (name == "bowl") return ObjectShape::kBowl;
  if (name == "plate") return ObjectShape::kPlate;
  throw InputError(where + ": unknown shape \"" + name +
                   "\" (box, cylinder, sphere, bowl, plate)");
}

const char* ObjectShapeName(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox: return "box";
    case ObjectShape::kCylinder: return "cylinder";
    case ObjectShape::kSphere: return "sphere";
    case ObjectShape::kBowl: return "bowl";
    case ObjectShape::kPlate: return "plate";
  }
  return "?";
}

ObjectGeometry BuildObjectGeometry(const ObjectSpec& spec) {
  const std::string where = "object '" + spec.name + "'";
  const Eigen::Vector3d& s = spec.size;
  if (!(spec.fixed || spec.mass > 0.0)) throw InputError(where + ": mass must be positive");
  std::vector<MassPiece> pieces;
  double bottom = 0.0;  // lowest point, in the construction frame
  switch (spec.shape) {
    case ObjectShape::kBox:
      if (!(s.minCoeff() > 0)) throw InputError(where + ": box size must be positive");
      pieces.push_back(Box(s, core::Pose::Identity()));
      bottom = -s.z() / 2;
      break;
    case ObjectShape::kCylinder:
    case ObjectShape::kPlate:
      if (!(s.x() > 0 && s.z() > 0)) throw InputError(where + ": radius and height must be positive");
      pieces.push_back(Cylinder(s.x(), s.z(), core::Pose::Identity()));
      bottom = -s.z() / 2;
      break;
    case ObjectShape::kSphere: {
      if (!(s.x() > 0)) throw InputError(where + ": radius must be positive");
      const double r = s.x();
      pieces.push_back({{core::ShapeKind::kSphere, Eigen::Vector3d::Constant(r),
                         core::Pose::Identity()},
                        4.0 / 3.0 * M_PI * r * r * r,
                        Eigen::Matrix3d::Identity() * (0.4 * r * r)});
      bottom = -r;
      break;
    }
    case ObjectShape::kBowl: {
      const double r = s.x(), t = s.y(), h = s.z();
      if (!(r > 0 && t > 0 && h > t && 2 * t < r)) {
        throw InputError(where + ": bowl size must be (outer radius, wall, height) with " +
                         "height > wall and radius > 2 wall");
      }
      // Base disc (a little smaller than the rim, as a bowl's foot) and vertical wall slabs
      // whose outer faces touch the rim circle.
      const double base_r = 0.7 * r;
      core::Pose X = core::Pose::Identity();
      X.translation().z() = t / 2;
      pieces.push_back(Cylinder(base_r, t, X));
      const double slab_len = 2 * r * std::tan(M_PI / kBowlWallSlabs) * 1.02;
      for (int k = 0; k < kBowlWallSlabs; ++k) {
        const double a = 2 * M_PI * k / kBowlWallSlabs;
        core::Pose Xk = core::Pose::Identity();
        Xk.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        Xk.translation() = Eigen::Vector3d((r - t / 2) * std::cos(a), (r - t / 2) * std::sin(a),
                                           t + (h - t) / 2);
        pieces.push_back(Box(Eigen::Vector3d(t, slab_len, h - t), Xk));
      }
      bottom = 0.0;
      break;
    }
  }
  // Distribute the mass by volume; move the origin to the centre of mass.
  double volume = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (const auto& p : pieces) {
    volume += p.volume;
    com += p.volume * p.piece.X_OP.translation();
  }
  com /= volume;
  const double mass = spec.fixed ? 1.0 : spec.mass;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  ObjectGeometry out;
  for (auto& p : pieces) {
    const double m = mass * p.volume / volume;
    const Eigen::Matrix3d R = p.piece.X_OP.linear();
    const Eigen::Vector3d d = p.piece.X_OP.translation() - com;
    inertia += m * (R * p.unit_inertia * R.transpose()) +
               m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    p.piece.X_OP.translation() -= com;
    out.pieces.push_back(p.piece);
  }
  // Every shape here is symmetric about z through the COM, so the inertia is diagonal up to
  // rounding; keep the diagonal.
  out.inertia_diagonal = inertia.diagonal();
  out.com_height = com.z() - bottom;
  return out;
}

core::Pose RestingPose(const ObjectSpec& spec, const ObjectGeometry& geometry,
                       double table_top_z) {
  core::Pose X = core::Pose::Identity();
  X.linear() = Eigen::AngleAxisd(spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(spec.xy.x(), spec.xy.y(), table_top_z + geometry.com_height);
  return X;
}

}  // namespace axisbench::sim
