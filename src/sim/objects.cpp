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

core::Pose At(double x, double y, double z) {
  core::Pose X = core::Pose::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

MassPiece Cylinder(double r, double h, const core::Pose& X);

// A ring of `n` vertical wall slabs whose outer faces touch the circle of radius r, from
// height z0 to z1.
void Ring(double r, double t, double z0, double z1, int n, std::vector<MassPiece>& out);

MassPiece Cylinder(double r, double h, const core::Pose& X) {
  const double side = (3 * r * r + h * h) / 12.0;
  return {{core::ShapeKind::kCylinder, Eigen::Vector3d(r, r, h), X},
          M_PI * r * r * h,
          Eigen::Matrix3d(Eigen::Vector3d(side, side, r * r / 2.0).asDiagonal())};
}

void Ring(double r, double t, double z0, double z1, int n, std::vector<MassPiece>& out) {
  const double slab_len = 2 * r * std::tan(M_PI / n) * 1.02;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    core::Pose Xk = At((r - t / 2) * std::cos(a), (r - t / 2) * std::sin(a), 0.5 * (z0 + z1));
    Xk.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(Box(Eigen::Vector3d(t, slab_len, z1 - z0), Xk));
  }
}

}  // namespace

ObjectShape ParseObjectShape(const std::string& name, const std::string& where) {
  if (name == "box") return ObjectShape::kBox;
  if (name == "cylinder") return ObjectShape::kCylinder;
  if (name == "sphere") return ObjectShape::kSphere;
  if (name == "bowl") return ObjectShape::kBowl;
  if (name == "plate") return ObjectShape::kPlate;
  if (name == "pot") return ObjectShape::kPot;
  if (name == "lid") return ObjectShape::kLid;
  if (name == "basket") return ObjectShape::kBasket;
  if (name == "moka") return ObjectShape::kMoka;
  throw InputError(where + ": unknown shape \"" + name +
                   "\" (box, cylinder, sphere, bowl, plate, pot, lid, basket, moka)");
}

const char* ObjectShapeName(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox: return "box";
    case ObjectShape::kCylinder: return "cylinder";
    case ObjectShape::kSphere: return "sphere";
    case ObjectShape::kBowl: return "bowl";
    case ObjectShape::kPlate: return "plate";
    case ObjectShape::kPot: return "pot";
    case ObjectShape::kLid: return "lid";
    case ObjectShape::kBasket: return "basket";
    case ObjectShape::kMoka: return "moka";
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
    case ObjectShape::kPot: {
      const double r = s.x(), t = s.y(), h = s.z();
      if (!(r > 0 && t > 0 && h > t && 2 * t < r)) {
        throw InputError(where + ": pot size must be (outer radius, wall, height) with " +
                         "height > wall and radius > 2 wall");
      }
      pieces.push_back(Cylinder(r, t, At(0, 0, t / 2)));
      Ring(r, t, t, h, kBowlWallSlabs, pieces);
      // Handles: bars 40 mm out of the wall along body +-x, 15 mm below the rim.
      const Eigen::Vector3d bar(kPotHandleLength, 0.02, 0.012);
      for (double side : {-1.0, 1.0}) {
        pieces.push_back(
            Box(bar, At(side * (r + bar.x() / 2 - t / 2), 0, h - kPotHandleHeightBelowRim)));
      }
      bottom = 0.0;
      break;
    }
    case ObjectShape::kLid: {
      const double r = s.x(), t = s.z();
      if (!(r > 0 && t > 0)) throw InputError(where + ": lid radius and thickness must be positive");
      pieces.push_back(Cylinder(r, t, At(0, 0, t / 2)));
      const double kr = kLidKnobRadiusFraction * r, kh = kLidKnobHeightFraction * r;
      pieces.push_back(Cylinder(kr, kh, At(0, 0, t + kh / 2)));
      bottom = 0.0;
      break;
    }
    case ObjectShape::kBasket: {
      const double w = kBasketWall;
      if (!(s.x() > 4 * w && s.y() > 4 * w && s.z() > 2 * w)) {
        throw InputError(where + ": basket size must exceed 4 walls across and 2 walls in height");
      }
      pieces.push_back(Box(Eigen::Vector3d(s.x(), s.y(), w), At(0, 0, w / 2)));
      const double wall_h = s.z() - w, zc = w + wall_h / 2;
      for (double side : {-1.0, 1.0}) {
        pieces.push_back(Box(Eigen::Vector3d(w, s.y(), wall_h), At(side * (s.x() - w) / 2, 0, zc)));
        pieces.push_back(
            Box(Eigen::Vector3d(s.x() - 2 * w, w, wall_h), At(0, side * (s.y() - w) / 2, zc)));
      }
      bottom = 0.0;
      break;
    }
    case ObjectShape::kMoka: {
      const double r = s.x(), h = s.z();
      if (!(r > 0 && h > 0)) throw InputError(where + ": moka radius and height must be positive");
      // Boiler (lower 45 %), collector (upper, 80 % of the radius), lid knob, handle bar.
      const double h0 = 0.45 * h, h1 = 0.47 * h, hk = h - h0 - h1;
      pieces.push_back(Cylinder(r, h0, At(0, 0, h0 / 2)));
      pieces.push_back(Cylinder(0.8 * r, h1, At(0, 0, h0 + h1 / 2)));
      pieces.push_back(Cylinder(0.2 * r, hk, At(0, 0, h0 + h1 + hk / 2)));
      const Eigen::Vector3d bar(0.7 * r, 0.3 * r, 0.2 * h);
      pieces.push_back(Box(bar, At(0.8 * r + bar.x() / 2 - 0.01, 0, h0 + 0.5 * h1)));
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
                       const PlanarPose& pose, double table_top_z) {
  core::Pose X = core::Pose::Identity();
  X.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.xy.x(), pose.xy.y(), table_top_z + geometry.com_height);
  if (spec.on_side) {
    X.linear() = X.linear() * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    X.translation().z() = table_top_z + spec.size.x();
  }
  return X;
}

}  // namespace axisbench::sim
