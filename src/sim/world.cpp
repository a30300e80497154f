#include "axisbench/sim/world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <Eigen/Eigenvalues>

#include "axisbench/core/error.hpp"
#include "axisbench/core/mesh.hpp"
#include "axisbench/core/resources.hpp"
#include "bench_access.hpp"
#include "bullet_convert.hpp"

namespace axisbench::sim {
namespace {

// Collision filter groups: robot links never collide with one another (the multibody has no
// self-collision either); everything else collides with everything.
constexpr int kGroupStatic = 1, kGroupRobot = 2, kGroupObject = 4;
constexpr int kMaskAll = kGroupStatic | kGroupRobot | kGroupObject;

// Object user index encodes what a collision object is: table, object i or robot body b.
constexpr int kUserTable = 1;
constexpr int kUserObjectBase = 1000;
constexpr int kUserRobotBase = 100;
constexpr int kUserArticulatedBase = 100000;
constexpr int kUserArticulatedStride = 1000;  // per articulated object: base + body + 1

// Cylinders collide as prisms of this many sides: flat facets give the multi-point contact
// manifolds that hold a grasp (Bullet's implicit cylinder touches a pad in a single point and
// creeps out of the fingers). The radial error is r (1 - cos(pi / n)), 0.14 mm at r = 3 cm.
constexpr int kCylinderSides = 32;
constexpr double kHullMargin = 0.0005;  // m; the hull is shrunk by it, so the surface is exact

std::unique_ptr<btCollisionShape> MakeCylinderHull(double radius, double length) {
  auto hull = std::make_unique<btConvexHullShape>();
  const double r = radius - kHullMargin, h = length / 2 - kHullMargin;
  for (int k = 0; k < kCylinderSides; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / kCylinderSides;
    for (double z : {-h, h}) hull->addPoint(btVector3(r * std::cos(a), r * std::sin(a), z), false);
  }
  hull->recalcLocalAabb();
  hull->setMargin(kHullMargin);
  return hull;
}

// A mesh collides as the convex hull of its vertices (inflated by the hull margin).
std::unique_ptr<btCollisionShape> MakeMeshHull(const std::vector<Eigen::Vector3f>& vertices) {
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& p : vertices) hull->addPoint(btVector3(p.x(), p.y(), p.z()), false);
  hull->recalcLocalAabb();
  hull->optimizeConvexHull();
  hull->setMargin(kHullMargin);
  return hull;
}

std::unique_ptr<btCollisionShape> MakePrimitive(core::ShapeKind kind, const Eigen::Vector3d& s) {
  switch (kind) {
    case core::ShapeKind::kBox:
      return std::make_unique<btBoxShape>(btVector3(s.x() / 2, s.y() / 2, s.z() / 2));
    case core::ShapeKind::kCylinder:
      return MakeCylinderHull(s.x(), s.z());
    case core::ShapeKind::kSphere:
      return std::make_unique<btSphereShape>(s.x());
    case core::ShapeKind::kCapsule:
      return std::make_unique<btCapsuleShapeZ>(s.x(), s.z());
    case core::ShapeKind::kMesh:
      break;
  }
  throw InternalError("MakePrimitive: meshes are built elsewhere");
}

}  // namespace

// The robot model mapped onto a Bullet multibody: URDF links joined by fixed joints are merged
// into the body of their nearest movable ancestor.
struct RobotLayout {
  struct LinkPlacement {
    int body = -1;                           // Bullet link index, -1 = base
    core::Pose X_BL = core::Pose::Identity();  // URDF link frame in the body (COM) frame
  };
  struct Body {
    int urdf_link = 0;  // the link that owns the body
    int joint = -1;     // model joint moving it (-1 for the base)
    int parent_body = -1;
    double mass = 0.0;
    Eigen::Vector3d inertia = Eigen::Vector3d::Zero();   // principal, at the COM
    core::Pose X_OB = core::Pose::Identity();             // body frame in the owner link frame
    bool gripper = false;
  };
  std::vector<LinkPlacement> links;  // per URDF link
  std::vector<Body> bodies;          // bodies[0] is the base, bodies[b + 1] is Bullet link b
  std::vector<int> movable_joints;   // model joint index per Bullet link
};

namespace {

// Pose of Bullet body `body` (-1: the base) of `mb`, recomputed from the joint positions so it
// is exact and current.
core::Pose BodyPoseOf(const btMultiBody* mb, int body) {
  if (body < 0) return FromBt(mb->getBaseWorldTransform());
  btTransform X;
  X.setOrigin(mb->localPosToWorld(body, btVector3(0, 0, 0)));
  X.setBasis(mb->localFrameToWorld(body, btMatrix3x3::getIdentity()));
  return FromBt(X);
}

// The Bullet link moved by model joint `joint`; throws InputError if the joint is fixed.
int BulletLinkOf(const RobotModel& m, const RobotLayout& lay, int joint) {
  for (size_t b = 0; b < lay.movable_joints.size(); ++b) {
    if (lay.movable_joints[b] == joint) return static_cast<int>(b);
  }
  throw InputError(m.source.string() + ": joint '" + m.joints[joint].name + "' is not movable");
}

RobotLayout BuildLayout(const RobotModel& model, int gripper_root_link) {
  RobotLayout layout;
  const int n = static_cast<int>(model.links.size());
  std::vector<int> owner(n, 0);
  std::vector<core::Pose> X_OL(n, core::Pose::Identity());  // link frame in its owner frame
  std::vector<int> owner_body(n, -2);
  for (int l = 0; l < n; ++l) {
    const int j = model.links[l].parent_joint;
    if (j < 0 || model.joints[j].movable()) {
      owner[l] = l;
      owner_body[l] = j < 0 ? -1 : static_cast<int>(layout.movable_joints.size());
      if (j >= 0) layout.movable_joints.push_back(j);
      RobotLayout::Body b;
      b.urdf_link = l;
      b.joint = j;
      layout.bodies.push_back(b);
    } else {
      const int p = model.joints[j].parent_link;
      owner[l] = owner[p];
      X_OL[l] = X_OL[p] * model.joints[j].X_PJ;
    }
  }
  std::vector<bool> in_gripper(n, false);
  for (int l = 0; l < n && gripper_root_link >= 0; ++l) {
    int a = l;
    while (a != gripper_root_link && model.links[a].parent_joint >= 0) {
      a = model.joints[model.links[a].parent_joint].parent_link;
    }
    in_gripper[l] = a == gripper_root_link;
  }
  // Mass properties of each body: the sum over its merged links.
  for (auto& body : layout.bodies) {
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (int l = 0; l < n; ++l) {
      if (owner[l] != body.urdf_link) continue;
      const Inertial& in = model.links[l].inertial;
      mass += in.mass;
      com += in.mass * (X_OL[l] * in.X_LI).translation();
      body.gripper = body.gripper || in_gripper[l];
    }
    if (body.joint < 0) {  // fixed base: its mass properties do not matter
      body.mass = std::max(mass, 1.0);
      body.inertia = Eigen::Vector3d::Ones();
      continue;
    }
    com /= mass;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (int l = 0; l < n; ++l) {
      if (owner[l] != body.urdf_link) continue;
      const Inertial& in = model.links[l].inertial;
      const core::Pose X = X_OL[l] * in.X_LI;
      const Eigen::Vector3d d = X.translation() - com;
      I += X.linear() * in.inertia * X.linear().transpose() +
           in.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d R = eig.eigenvectors();
    if (R.determinant() < 0) R.col(2) = -R.col(2);
    // Prefer the identity when the tensor is already diagonal (keeps frames readable).
    if ((I - Eigen::Matrix3d(I.diagonal().asDiagonal())).cwiseAbs().maxCoeff() < 1e-12) {
      R.setIdentity();
    }
    body.mass = mass;
    body.inertia = (R.transpose() * I * R).diagonal().cwiseMax(1e-9);
    body.X_OB.linear() = R;
    body.X_OB.translation() = com;
  }
  std::vector<int> body_of_owner(n, -1);
  for (size_t b = 0; b < layout.bodies.size(); ++b) {
    body_of_owner[layout.bodies[b].urdf_link] = static_cast<int>(b);
  }
  for (auto& body : layout.bodies) {
    if (body.joint >= 0) {
      const int parent_link = model.joints[body.joint].parent_link;
      body.parent_body = body_of_owner[owner[parent_link]] - 1;
    }
  }
  layout.links.resize(n);
  for (int l = 0; l < n; ++l) {
    const auto& body = layout.bodies[body_of_owner[owner[l]]];
    layout.links[l].body = body_of_owner[owner[l]] - 1;
    layout.links[l].X_BL = body.X_OB.inverse() * X_OL[l];
  }
  return layout;
}

}  // namespace

namespace {
// The key of a collision mesh in WorldModel::Impl::mesh_vertices: its file and scale.
std::string MeshKey(const std::string& path, const Eigen::Vector3d& scale) {
  char text[96];
  std::snprintf(text, sizeof text, "|%a|%a|%a", scale.x(), scale.y(), scale.z());
  return path + text;
}
}  // namespace

struct WorldModel::Impl {
  WorldSpec spec;
  RobotModel model;
  ArmKinematics arm;
  RobotLayout layout;
  std::vector<ObjectGeometry> object_geometry;
  struct Articulation {
    RobotModel model;
    RobotLayout layout;
  };
  std::vector<Articulation> articulated;
  int tcp_link = -1;
  int finger_joint = -1;          // model index of the master finger joint
  std::vector<int> finger_joints;  // master first, then its mimics
  std::vector<int> arm_bullet_links;     // Bullet link index per arm dof
  std::vector<int> finger_bullet_links;  // Bullet link index per finger joint
  double dt = 0.0;
  int substeps = 0;
  // Vertices of every collision mesh of the robot and the articulated objects, loaded once
  // (MeshKey -> positions, scaled): each episode builds its hulls from these.
  std::map<std::string, std::vector<Eigen::Vector3f>> mesh_vertices;

  explicit Impl(WorldSpec s)
      : spec(std::move(s)),
        model(LoadUrdf(core::ResolveResource(spec.robot_urdf))),
        arm(model, spec.control.tcp_link) {
    const auto& pc = spec.physics;
    if (!(pc.physics_hz > 0 && pc.control_hz > 0 && pc.solver_iterations > 0)) {
      throw InputError("physics: rates and solver_iterations must be positive");
    }
    const double ratio = pc.physics_hz / pc.control_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) {
      throw InputError("physics: physics_hz / control_hz must be a positive integer");
    }
    substeps = static_cast<int>(std::round(ratio));
    dt = 1.0 / pc.physics_hz;
    tcp_link = model.LinkIndex(spec.control.tcp_link);
    finger_joint = model.JointIndex(spec.control.finger_joint);
    finger_joints.push_back(finger_joint);
    for (size_t j = 0; j < model.joints.size(); ++j) {
      if (model.joints[j].mimic && model.joints[j].mimic->joint == finger_joint) {
        finger_joints.push_back(static_cast<int>(j));
      }
    }
    if (static_cast<int>(spec.control.home_q.size()) != arm.dof()) {
      throw InputError("control.home_q: expected " + std::to_string(arm.dof()) + " values");
    }
    layout = BuildLayout(model, model.joints[finger_joint].parent_link);
    for (int j : arm.joint_indices()) arm_bullet_links.push_back(BulletLinkOf(model, layout, j));
    for (int j : finger_joints) finger_bullet_links.push_back(BulletLinkOf(model, layout, j));
    for (const auto& o : spec.objects) object_geometry.push_back(BuildObjectGeometry(o));
    for (const auto& as : spec.articulated) {
      Articulation a;
      a.model = LoadUrdf(core::ResolveResource(as.urdf));
      a.layout = BuildLayout(a.model, -1);
      articulated.push_back(std::move(a));
    }
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      for (size_t k = 0; k < i; ++k) {
        if (spec.objects[i].name == spec.objects[k].name) {
          throw InputError("objects: duplicate object name '" + spec.objects[i].name + "'");
        }
      }
    }
    LoadCollisionMeshes(model);
    for (const auto& a : articulated) LoadCollisionMeshes(a.model);
  }

  void LoadCollisionMeshes(const RobotModel& m) {
    for (const auto& link : m.links) {
      for (const auto& c : link.collisions) {
        if (c.geometry.kind != core::ShapeKind::kMesh) continue;
        const std::string key = MeshKey(c.geometry.mesh_path, c.geometry.mesh_scale);
        if (mesh_vertices.count(key)) continue;
        mesh_vertices[key] = core::LoadMesh(c.geometry.mesh_path, c.geometry.mesh_scale).positions;
      }
    }
  }

  const std::vector<Eigen::Vector3f>& MeshVertices(const Geometry& g) const {
    return mesh_vertices.at(MeshKey(g.mesh_path, g.mesh_scale));
  }

  Eigen::VectorXd HomeQ() const {
    return Eigen::Map<const Eigen::VectorXd>(spec.control.home_q.data(), arm.dof());
  }

  double FingerOpenTarget() const { return model.joints[finger_joint].upper; }

  double MimicTarget(int joint, double master) const {
    const Joint& j = model.joints[joint];
    return j.mimic ? j.mimic->multiplier * master + j.mimic->offset : master;
  }

  // Throws InputError unless `p` places every object and articulated object of the spec.
  void CheckPlacement(const Placement& p) const {
    if (p.objects.size() != spec.objects.size() ||
        p.articulated.size() != spec.articulated.size()) {
      throw InputError("placement has " + std::to_string(p.objects.size()) + " objects and " +
                       std::to_string(p.articulated.size()) +
                       " articulated objects; the world has " +
                       std::to_string(spec.objects.size()) + " and " +
                       std::to_string(spec.articulated.size()));
    }
  }
};

struct World::Impl {
  std::shared_ptr<const WorldModel> shared_model;
  const WorldModel::Impl& data;  // *shared_model's
  // The model's parts under their names, so the physics code reads the same with or without
  // the split (all immutable here).
  const WorldSpec& spec;
  const RobotModel& model;
  const ArmKinematics& arm;
  const RobotLayout& layout;
  const std::vector<ObjectGeometry>& object_geometry;
  const std::vector<WorldModel::Impl::Articulation>& articulated;
  const int tcp_link;
  const int finger_joint;
  const std::vector<int>& finger_joints;
  const std::vector<int>& arm_bullet_links;
  const std::vector<int>& finger_bullet_links;
  const double dt;
  const int substeps;

  // The episode's placement and the articulated bases' world poses it gives.
  Placement placement;
  std::vector<core::Pose> articulated_X_WB;
  // Per-episode Bullet objects (rebuilt on Reset).
  struct Physics {
    std::unique_ptr<btDefaultCollisionConfiguration> config;
    std::unique_ptr<btCollisionDispatcher> dispatcher;
    // btSimpleBroadphase, not btDbvtBroadphase: the dbvt rebalances its tree by comparing node
    // addresses (btDbvt.cpp's sort()), so the order it reports pairs in, hence the contact and
    // solver order, depended on the heap: a world rebuilt by SetState stepped differently from
    // the one it restored. The simple broadphase tests every pair of proxies in creation order
    // (O(n^2), over the 20-30 proxies of a scene).
    std::unique_ptr<btSimpleBroadphase> broadphase;
    std::unique_ptr<btMultiBodyConstraintSolver> solver;
    std::unique_ptr<btMultiBodyDynamicsWorld> world;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::unique_ptr<btMultiBody> robot;
    std::vector<std::unique_ptr<btMultiBody>> articulated;
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
    std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
    std::vector<btMultiBodyJointMotor*> arm_motors, finger_motors;
    std::unique_ptr<btRigidBody> table;
    std::vector<std::unique_ptr<btRigidBody>> objects;
    ~Physics() {
      if (!world) return;
      for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
      for (auto& o : objects) world->removeRigidBody(o.get());
      if (table) world->removeRigidBody(table.get());
      for (auto& c : colliders) world->removeCollisionObject(c.get());
      if (robot) world->removeMultiBody(robot.get());
      for (auto& a : articulated) world->removeMultiBody(a.get());
    }
  };
  std::unique_ptr<Physics> phys;

  // Controller state.
  double time = 0.0;
  Eigen::VectorXd q_cmd;  // arm joint targets at the end of the last control period
  core::Pose tcp_target = core::Pose::Identity();
  // Where BuildObjects creates the objects when non-empty (a state being restored): bodies
  // born at their poses make the same broadphase, hence the same contact order, as a world
  // that started there.
  std::vector<core::Pose> start_object_poses;
  double finger_target = 0.0;  // the commanded master finger position (from the action)
  double finger_cmd = 0.0;     // what the motors track: follows the target at the joint's
                               // URDF speed limit, so a close command squeezes, not slams
  std::vector<double>* motor_log = nullptr;  // RecordMotorTargets

  Impl(std::shared_ptr<const WorldModel> model_ptr, const WorldModel::Impl& mi, Placement p)
      : shared_model(std::move(model_ptr)),
        data(mi),
        spec(data.spec),
        model(data.model),
        arm(data.arm),
        layout(data.layout),
        object_geometry(data.object_geometry),
        articulated(data.articulated),
        tcp_link(data.tcp_link),
        finger_joint(data.finger_joint),
        finger_joints(data.finger_joints),
        arm_bullet_links(data.arm_bullet_links),
        finger_bullet_links(data.finger_bullet_links),
        dt(data.dt),
        substeps(data.substeps) {
    Place(std::move(p));
    Reset();
  }

  void Place(Placement p) {
    data.CheckPlacement(p);
    placement = std::move(p);
    articulated_X_WB.clear();
    for (size_t i = 0; i < spec.articulated.size(); ++i) {
      const PlanarPose& at = placement.articulated[i];
      core::Pose X_WB = core::Pose::Identity();
      X_WB.linear() = Eigen::AngleAxisd(at.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      X_WB.translation() =
          Eigen::Vector3d(at.xy.x(), at.xy.y(), spec.table.top_z() + spec.articulated[i].z);
      articulated_X_WB.push_back(X_WB);
    }
  }

  Eigen::VectorXd HomeQ() const { return data.HomeQ(); }
  double FingerOpenTarget() const { return data.FingerOpenTarget(); }
  double MimicTarget(int joint, double master) const { return data.MimicTarget(joint, master); }

  btCollisionShape* Own(std::unique_ptr<btCollisionShape> s) {
    phys->shapes.push_back(std::move(s));
    return phys->shapes.back().get();
  }

  btCollisionShape* BodyShape(const RobotModel& m, const RobotLayout& lay, int body) {
    auto compound = std::make_unique<btCompoundShape>();
    for (size_t l = 0; l < m.links.size(); ++l) {
      if (lay.links[l].body != body) continue;
      for (const auto& c : m.links[l].collisions) {
        btCollisionShape* child;
        if (c.geometry.kind == core::ShapeKind::kMesh) {
          child = Own(MakeMeshHull(data.MeshVertices(c.geometry)));
        } else {
          child = Own(MakePrimitive(c.geometry.kind, c.geometry.size));
        }
        compound->addChildShape(ToBt(lay.links[l].X_BL * c.X_LG), child);
      }
    }
    return Own(std::move(compound));
  }

  // A fixed-base multibody of `m` with its base frame at X_WB: links, colliders (user index
  // user_base + body + 1) and joint limits. The robot adds motors and couplings on top.
  std::unique_ptr<btMultiBody> BuildMultiBody(const RobotModel& m, const RobotLayout& lay,
                                              const core::Pose& X_WB, int user_base, bool robot,
                                              double friction) {
    const int num_links = static_cast<int>(lay.movable_joints.size());
    const auto& base = lay.bodies[0];
    auto owned = std::make_unique<btMultiBody>(num_links, base.mass, ToBt(base.inertia), true,
                                               false);
    btMultiBody* mb = owned.get();
    mb->setBaseWorldTransform(ToBt(X_WB));
    for (int b = 0; b < num_links; ++b) {
      const auto& body = lay.bodies[b + 1];
      const Joint& joint = m.joints[body.joint];
      // Joint frame in the parent body frame; the child body frame in the joint frame at q = 0.
      const core::Pose X_PbJ = lay.links[joint.parent_link].X_BL * joint.X_PJ;
      const core::Pose& X_JB = body.X_OB;
      const Eigen::Matrix3d R_PbB = X_PbJ.linear() * X_JB.linear();
      const btQuaternion rot_parent_to_this = ToBtQuat(Eigen::Matrix3d(R_PbB.transpose()));
      const Eigen::Vector3d axis_B = X_JB.linear().transpose() * joint.axis;
      const Eigen::Vector3d pivot_in_parent = X_PbJ.translation();
      const Eigen::Vector3d pivot_to_com_in_this =
          X_JB.linear().transpose() * X_JB.translation();
      if (joint.type == JointType::kPrismatic) {
        mb->setupPrismatic(b, body.mass, ToBt(body.inertia), body.parent_body,
                           rot_parent_to_this, ToBt(axis_B), ToBt(pivot_in_parent),
                           ToBt(pivot_to_com_in_this), true);
      } else {
        mb->setupRevolute(b, body.mass, ToBt(body.inertia), body.parent_body, rot_parent_to_this,
                          ToBt(axis_B), ToBt(pivot_in_parent), ToBt(pivot_to_com_in_this), true);
      }
    }
    mb->finalizeMultiDof();
    mb->setHasSelfCollision(false);
    mb->setLinearDamping(0.0);
    mb->setAngularDamping(0.0);
    mb->setUseGyroTerm(true);
    const int group = robot ? kGroupRobot : kGroupObject;
    phys->world->addMultiBody(mb, group, robot ? kMaskAll & ~kGroupRobot : kMaskAll);

    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_m;
    mb->forwardKinematics(scratch_q, scratch_m);
    for (int b = -1; b < num_links; ++b) {
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb, b);
      col->setCollisionShape(BodyShape(m, lay, b));
      const bool finger = robot && b >= 0 && lay.bodies[b + 1].gripper &&
                          m.joints[lay.bodies[b + 1].joint].type == JointType::kPrismatic;
      col->setFriction(finger ? spec.control.finger_friction : friction);
      // Friction anchors keep static contacts from creeping (a held object would otherwise
      // slide out of the fingers by about a millimetre per second).
      col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      col->setUserIndex(user_base + b + 1);
      col->setWorldTransform(b < 0 ? mb->getBaseWorldTransform()
                                   : mb->getLink(b).m_cachedWorldTransform);
      if (b < 0) {
        // A fixed base is static: it needs no contacts with the table or other statics.
        col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
        phys->world->addCollisionObject(col.get(), kGroupStatic, kMaskAll & ~kGroupStatic);
        mb->setBaseCollider(col.get());
      } else {
        phys->world->addCollisionObject(col.get(), group,
                                        robot ? kMaskAll & ~kGroupRobot : kMaskAll);
        mb->getLink(b).m_collider = col.get();
      }
      phys->colliders.push_back(std::move(col));
    }
    for (int b = 0; b < num_links; ++b) {
      const Joint& joint = m.joints[lay.movable_joints[b]];
      if (std::isfinite(joint.lower) && std::isfinite(joint.upper)) {
        AddConstraint(std::make_unique<btMultiBodyJointLimitConstraint>(mb, b, joint.lower,
                                                                        joint.upper));
      }
    }
    return owned;
  }

  void BuildArticulated() {
    for (size_t i = 0; i < articulated.size(); ++i) {
      const auto& a = articulated[i];
      const ArticulatedSpec& as = spec.articulated[i];
      auto mb = BuildMultiBody(a.model, a.layout, articulated_X_WB[i],
                               kUserArticulatedBase + kUserArticulatedStride * static_cast<int>(i),
                               false, as.friction);
      // Coulomb joint friction: a velocity motor toward zero with a bounded force.
      for (int b = 0; b < mb->getNumLinks(); ++b) {
        if (as.joint_friction > 0) {
          auto motor = std::make_unique<btMultiBodyJointMotor>(mb.get(), b, 0.0,
                                                               as.joint_friction * dt);
          AddConstraint(std::move(motor));
        }
      }
      phys->articulated.push_back(std::move(mb));
    }
  }

  void BuildRobot() {
    phys->robot = BuildMultiBody(model, layout, core::Pose::Identity(), kUserRobotBase, true,
                                 spec.control.link_friction);
    btMultiBody* mb = phys->robot.get();
    // Motors bounded by the URDF efforts (impulse = force * dt).
    for (int b : arm_bullet_links) phys->arm_motors.push_back(AddMotor(b));
    for (int b : finger_bullet_links) phys->finger_motors.push_back(AddMotor(b));
    // Mimic joints are coupled mechanically, as the RG2's linkage couples its fingers: the
    // gear row enforces q_follower = multiplier * q_master + offset. Without it the two
    // force-limited finger motors balance at any sideways position and a held object drifts.
    for (size_t k = 1; k < finger_joints.size(); ++k) {
      const Mimic& m = *model.joints[finger_joints[k]].mimic;
      auto gear = std::make_unique<btMultiBodyGearConstraint>(
          mb, finger_bullet_links[0], mb, finger_bullet_links[k], btVector3(0, 0, 0),
          btVector3(0, 0, 0), btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
      // Row: qd_master + ratio * qd_follower = 0, position target q_master + ratio * q_follower.
      gear->setGearRatio(-1.0 / m.multiplier);
      gear->setRelativePositionTarget(-m.offset / m.multiplier);
      gear->setErp(spec.control.mimic_erp);
      gear->setMaxAppliedImpulse(spec.control.mimic_max_force * dt);
      AddConstraint(std::move(gear));
    }
  }

  btMultiBodyJointMotor* AddMotor(int bullet_link) {
    const Joint& joint = model.joints[layout.movable_joints[bullet_link]];
    auto motor = std::make_unique<btMultiBodyJointMotor>(phys->robot.get(), bullet_link, 0.0,
                                                         joint.effort * dt);
    auto* raw = motor.get();
    AddConstraint(std::move(motor));
    return raw;
  }

  void AddConstraint(std::unique_ptr<btMultiBodyConstraint> c) {
    phys->world->addMultiBodyConstraint(c.get());
    phys->constraints.push_back(std::move(c));
  }

  void BuildTable() {
    const auto& t = spec.table;
    btCollisionShape* shape = Own(MakePrimitive(core::ShapeKind::kBox, t.size));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape);
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(ToBt(t.center));
    info.m_friction = t.friction;
    phys->table = std::make_unique<btRigidBody>(info);
    phys->table->setUserIndex(kUserTable);
    phys->world->addRigidBody(phys->table.get(), kGroupStatic, kMaskAll & ~kGroupStatic);
  }

  void BuildObjects() {
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      const ObjectSpec& o = spec.objects[i];
      const ObjectGeometry& g = object_geometry[i];
      btCollisionShape* shape;
      if (g.pieces.size() == 1 && g.pieces[0].X_OP.isApprox(core::Pose::Identity())) {
        shape = Own(MakePrimitive(g.pieces[0].kind, g.pieces[0].size));
      } else {
        auto compound = std::make_unique<btCompoundShape>();
        for (const auto& p : g.pieces) {
          compound->addChildShape(ToBt(p.X_OP), Own(MakePrimitive(p.kind, p.size)));
        }
        shape = Own(std::move(compound));
      }
      const double mass = o.fixed ? 0.0 : o.mass;
      btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape,
                                                    o.fixed ? btVector3(0, 0, 0)
                                                            : ToBt(g.inertia_diagonal));
      info.m_startWorldTransform = ToBt(start_object_poses.empty()
                                            ? RestingPose(o, g, placement.objects[i],
                                                          spec.table.top_z())
                                            : start_object_poses[i]);
      info.m_friction = o.friction;
      info.m_rollingFriction = o.rolling_friction;
      info.m_spinningFriction = o.spinning_friction;
      info.m_restitution = o.restitution;
      auto body = std::make_unique<btRigidBody>(info);
      // Objects at rest sleep (the solver skips them) until something touches them; the
      // thresholds are low enough that nothing visibly moving is frozen. Sleep state is part
      // of GetState, so restores stay exact.
      body->setSleepingThresholds(spec.physics.sleep_linear_velocity,
                                  spec.physics.sleep_angular_velocity);
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      body->setUserIndex(kUserObjectBase + static_cast<int>(i));
      const int group = o.fixed ? kGroupStatic : kGroupObject;
      phys->world->addRigidBody(body.get(), group,
                                o.fixed ? (kMaskAll & ~kGroupStatic) : kMaskAll);
      phys->objects.push_back(std::move(body));
    }
  }

  void Reset() {
    phys.reset();
    phys = std::make_unique<Physics>();
    phys->config = std::make_unique<btDefaultCollisionConfiguration>();
    phys->dispatcher = std::make_unique<btCollisionDispatcher>(phys->config.get());
    phys->broadphase = std::make_unique<btSimpleBroadphase>();
    phys->solver = std::make_unique<btMultiBodyConstraintSolver>();
    phys->world = std::make_unique<btMultiBodyDynamicsWorld>(
        phys->dispatcher.get(), phys->broadphase.get(), phys->solver.get(), phys->config.get());
    phys->world->setGravity(btVector3(0, 0, -spec.physics.gravity));
    phys->world->getSolverInfo().m_numIterations = spec.physics.solver_iterations;
    BuildTable();
    BuildRobot();
    BuildObjects();
    BuildArticulated();
    time = 0.0;
    SetArm(HomeQ());
    SetFingers(FingerOpenTarget(), 0.0);
    finger_target = finger_cmd = FingerOpenTarget();
    ApplyTargets(q_cmd, Eigen::VectorXd::Zero(arm.dof()));
    SyncColliders();
  }

  void SetArm(const Eigen::VectorXd& q) {
    for (int k = 0; k < arm.dof(); ++k) {
      phys->robot->setJointPos(arm_bullet_links[k], q[k]);
      phys->robot->setJointVel(arm_bullet_links[k], 0.0);
    }
    q_cmd = q;
    tcp_target = arm.Fk(q);
  }

  void SetFingers(double master, double velocity) {
    for (size_t k = 0; k < finger_joints.size(); ++k) {
      phys->robot->setJointPos(finger_bullet_links[k], MimicTarget(finger_joints[k], master));
      phys->robot->setJointVel(finger_bullet_links[k], velocity);
    }
  }

  void ApplyTargets(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    const auto& c = spec.control;
    for (int k = 0; k < arm.dof(); ++k) {
      phys->arm_motors[k]->setPositionTarget(q[k], c.motor_position_gain);
      phys->arm_motors[k]->setVelocityTarget(qd[k], c.motor_velocity_gain);
    }
    for (size_t k = 0; k < finger_joints.size(); ++k) {
      phys->finger_motors[k]->setPositionTarget(MimicTarget(finger_joints[k], finger_cmd),
                                                c.motor_position_gain);
      phys->finger_motors[k]->setVelocityTarget(0.0, c.motor_velocity_gain);
    }
  }

  // Link colliders follow the joint positions (after a teleport or state restore).
  void SyncColliders() {
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_m;
    phys->robot->forwardKinematics(scratch_q, scratch_m);
    phys->robot->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
    for (auto& a : phys->articulated) {
      a->forwardKinematics(scratch_q, scratch_m);
      a->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
    }
  }

  void StepPhysics(int n) {
    for (int i = 0; i < n; ++i) {
      phys->world->stepSimulation(dt, 0, dt);
      time += dt;
    }
  }

  void Step(const Action& a) {
    if (!a.allFinite()) throw Error("action contains a non-finite value");
    const auto& c = spec.control;
    Eigen::Vector3d dp = a.head<3>();
    if (dp.norm() > c.max_translation_per_step) dp *= c.max_translation_per_step / dp.norm();
    Eigen::Vector3d dr = a.segment<3>(3);
    if (dr.norm() > c.max_rotation_per_step) dr *= c.max_rotation_per_step / dr.norm();
    tcp_target.translation() += dp;
    tcp_target.linear() = core::RotationFromAxisAngle(dr) * tcp_target.linear();
    IkOptions ik = c.ik;
    ik.restarts = 0;  // stay on the current branch: continuity over an exact solution
    Eigen::VectorXd q_new = arm.SolveIk(tcp_target, q_cmd, ik).q;
    // Joint speed limits bound the per-period change.
    const double period = substeps * dt;
    for (int k = 0; k < arm.dof(); ++k) {
      const double vmax = model.joints[arm.joint_indices()[k]].velocity * period;
      q_new[k] = q_cmd[k] + std::clamp(q_new[k] - q_cmd[k], -vmax, vmax);
    }
    const double g = std::clamp(a[6], -1.0, 1.0);
    const Joint& finger = model.joints[finger_joint];
    finger_target = finger.lower + (finger.upper - finger.lower) * (1.0 - g) / 2.0;
    const Eigen::VectorXd qd = (q_new - q_cmd) / period;
    const double finger_step = finger.velocity * dt;
    for (int s = 1; s <= substeps; ++s) {
      const double f = static_cast<double>(s) / substeps;
      finger_cmd += std::clamp(finger_target - finger_cmd, -finger_step, finger_step);
      const Eigen::VectorXd q = q_cmd + f * (q_new - q_cmd);
      ApplyTargets(q, qd);
      if (motor_log) LogTargets(q, qd);
      StepPhysics(1);
    }
    q_cmd = q_new;
    ApplyTargets(q_cmd, Eigen::VectorXd::Zero(arm.dof()));
  }

  // The targets ApplyTargets(q, qd) gave each motor, in ReplayMotorTargets' layout.
  void LogTargets(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    for (int k = 0; k < arm.dof(); ++k) motor_log->insert(motor_log->end(), {q[k], qd[k]});
    for (size_t k = 0; k < finger_joints.size(); ++k) {
      motor_log->insert(motor_log->end(), {MimicTarget(finger_joints[k], finger_cmd), 0.0});
    }
  }

  // The plain Bullet loop: set each motor's targets, step; nothing else.
  void ReplayMotorTargets(std::span<const double> log) {
    const double kp = spec.control.motor_position_gain, kd = spec.control.motor_velocity_gain;
    const size_t per_step = 2 * (phys->arm_motors.size() + phys->finger_motors.size());
    AXB_CHECK(log.size() % per_step == 0, "motor target log of a partial substep");
    btMultiBodyDynamicsWorld& w = *phys->world;
    for (size_t i = 0; i < log.size(); i += per_step) {
      const double* t = log.data() + i;
      for (btMultiBodyJointMotor* m : phys->arm_motors) {
        m->setPositionTarget(t[0], kp);
        m->setVelocityTarget(t[1], kd);
        t += 2;
      }
      for (btMultiBodyJointMotor* m : phys->finger_motors) {
        m->setPositionTarget(t[0], kp);
        m->setVelocityTarget(t[1], kd);
        t += 2;
      }
      w.stepSimulation(dt, 0, dt);
      time += dt;
    }
  }

  core::Pose BodyPose(int body) const { return BodyPoseOf(phys->robot.get(), body); }

  core::Pose LinkPose(int link) const {
    return BodyPose(layout.links[link].body) * layout.links[link].X_BL;
  }

  bool Matches(const btCollisionObject* o, BodyRef r) const {
    const int u = o->getUserIndex();
    switch (r.kind) {
      case BodyRef::Kind::kTable: return u == kUserTable;
      case BodyRef::Kind::kObject: return u == kUserObjectBase + r.index;
      case BodyRef::Kind::kRobotLink:
        return u == kUserRobotBase + layout.links[r.index].body + 1;
      case BodyRef::Kind::kGripper: {
        const int b = u - kUserRobotBase;
        return u >= kUserRobotBase && u < kUserObjectBase &&
               b < static_cast<int>(layout.bodies.size()) && layout.bodies[b].gripper;
      }
      case BodyRef::Kind::kArticulated: {
        const int lo = kUserArticulatedBase + kUserArticulatedStride * r.index;
        return u >= lo && u < lo + kUserArticulatedStride;
      }
    }
    return false;
  }
};

WorldModel::WorldModel(WorldSpec spec) : impl_(std::make_unique<const Impl>(std::move(spec))) {}
WorldModel::~WorldModel() = default;

const WorldSpec& WorldModel::spec() const { return impl_->spec; }
const RobotModel& WorldModel::robot_model() const { return impl_->model; }
const ArmKinematics& WorldModel::arm() const { return impl_->arm; }
double WorldModel::control_period() const { return impl_->substeps * impl_->dt; }
int WorldModel::substeps_per_control() const { return impl_->substeps; }
int WorldModel::num_objects() const { return static_cast<int>(impl_->spec.objects.size()); }
int WorldModel::num_articulated() const { return static_cast<int>(impl_->articulated.size()); }

int WorldModel::ObjectIndex(const std::string& name) const {
  for (int i = 0; i < num_objects(); ++i) {
    if (impl_->spec.objects[i].name == name) return i;
  }
  throw InputError("no object named '" + name + "'");
}

int WorldModel::ArticulatedIndex(const std::string& name) const {
  for (int i = 0; i < num_articulated(); ++i) {
    if (impl_->spec.articulated[i].name == name) return i;
  }
  throw InputError("no articulated object named '" + name + "'");
}

const ObjectGeometry& WorldModel::object_geometry(int i) const {
  return impl_->object_geometry.at(i);
}

const RobotModel& WorldModel::articulated_model(int i) const {
  return impl_->articulated.at(i).model;
}

World::World(std::shared_ptr<const WorldModel> model, Placement placement) {
  if (!model) throw InternalError("World: null model");
  const WorldModel::Impl& m = *model->impl_;
  impl_ = std::make_unique<Impl>(std::move(model), m, std::move(placement));
}
World::World(WorldSpec spec, Placement placement)
    : World(std::make_shared<const WorldModel>(std::move(spec)), std::move(placement)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldModel& World::model() const { return *impl_->shared_model; }
const std::shared_ptr<const WorldModel>& World::shared_model() const {
  return impl_->shared_model;
}
const Placement& World::placement() const { return impl_->placement; }
const WorldSpec& World::spec() const { return impl_->spec; }
const RobotModel& World::robot_model() const { return impl_->model; }
const ArmKinematics& World::arm() const { return impl_->arm; }
double World::time() const { return impl_->time; }
double World::control_period() const { return model().control_period(); }
int World::substeps_per_control() const { return impl_->substeps; }

void World::Reset() { impl_->Reset(); }
void World::Reset(Placement placement) {
  impl_->Place(std::move(placement));
  impl_->Reset();
}
void World::Step(const Action& action) { impl_->Step(action); }
void World::StepPhysics(int substeps) { impl_->StepPhysics(substeps); }

void BenchAccess::RecordMotorTargets(World& world, std::vector<double>* log) {
  world.impl_->motor_log = log;
}
void BenchAccess::ReplayMotorTargets(World& world, std::span<const double> log) {
  world.impl_->ReplayMotorTargets(log);
}
int BenchAccess::NumMotors(const World& world) {
  const auto& phys = *world.impl_->phys;
  return static_cast<int>(phys.arm_motors.size() + phys.finger_motors.size());
}

Eigen::VectorXd World::ArmPositions() const {
  Eigen::VectorXd q(impl_->arm.dof());
  for (int k = 0; k < q.size(); ++k) q[k] = impl_->phys->robot->getJointPos(impl_->arm_bullet_links[k]);
  return q;
}

Eigen::VectorXd World::ArmVelocities() const {
  Eigen::VectorXd v(impl_->arm.dof());
  for (int k = 0; k < v.size(); ++k) v[k] = impl_->phys->robot->getJointVel(impl_->arm_bullet_links[k]);
  return v;
}

Eigen::Vector2d World::FingerPositions() const {
  const auto& links = impl_->finger_bullet_links;
  const btMultiBody* mb = impl_->phys->robot.get();
  return {mb->getJointPos(links[0]), links.size() > 1 ? mb->getJointPos(links[1]) : 0.0};
}

core::Pose World::TcpPose() const { return impl_->LinkPose(impl_->tcp_link); }
core::Pose World::TcpTarget() const { return impl_->tcp_target; }
core::Pose World::LinkPose(const std::string& link) const {
  return impl_->LinkPose(impl_->model.LinkIndex(link));
}

void World::SetArmPositions(const Eigen::VectorXd& q) {
  if (q.size() != impl_->arm.dof()) throw InputError("SetArmPositions: wrong number of joints");
  impl_->SetArm(q);
  impl_->ApplyTargets(q, Eigen::VectorXd::Zero(q.size()));
  impl_->SyncColliders();
}

int World::num_objects() const { return model().num_objects(); }
int World::num_articulated() const { return model().num_articulated(); }
int World::ArticulatedIndex(const std::string& name) const {
  return model().ArticulatedIndex(name);
}

namespace {
int BulletLinkOfJoint(const RobotModel& m, const RobotLayout& lay, const std::string& joint) {
  return BulletLinkOf(m, lay, m.JointIndex(joint));
}
}  // namespace

double World::ArticulatedJointPosition(int i, const std::string& joint) const {
  const auto& a = impl_->articulated.at(i);
  return impl_->phys->articulated[i]->getJointPos(BulletLinkOfJoint(a.model, a.layout, joint));
}

void World::SetArticulatedJointPosition(int i, const std::string& joint, double q) {
  const auto& a = impl_->articulated.at(i);
  btMultiBody* mb = impl_->phys->articulated[i].get();
  const int b = BulletLinkOfJoint(a.model, a.layout, joint);
  mb->setJointPos(b, q);
  mb->setJointVel(b, 0.0);
  impl_->SyncColliders();
}

core::Pose World::ArticulatedLinkPose(int i, const std::string& link) const {
  const auto& a = impl_->articulated.at(i);
  const auto& placement = a.layout.links[a.model.LinkIndex(link)];
  return BodyPoseOf(impl_->phys->articulated[i].get(), placement.body) * placement.X_BL;
}

const RobotModel& World::articulated_model(int i) const { return model().articulated_model(i); }

int World::ObjectIndex(const std::string& name) const { return model().ObjectIndex(name); }

core::Pose World::ObjectPose(int i) const {
  return FromBt(impl_->phys->objects.at(i)->getWorldTransform());
}

Eigen::Vector3d World::ObjectLinearVelocity(int i) const {
  return FromBt(impl_->phys->objects.at(i)->getLinearVelocity());
}

void World::SetObjectPose(int i, const core::Pose& X_WO) {
  btRigidBody* body = impl_->phys->objects.at(i).get();
  body->setWorldTransform(ToBt(X_WO));
  body->setLinearVelocity(btVector3(0, 0, 0));
  body->setAngularVelocity(btVector3(0, 0, 0));
  body->clearForces();
  body->activate(true);
  impl_->phys->world->updateSingleAabb(body);
}

const ObjectGeometry& World::object_geometry(int i) const { return model().object_geometry(i); }

bool World::Touching(BodyRef a, BodyRef b, double distance) const {
  // A fresh narrow-phase query of the current poses; the solver's persistent manifolds are
  // neither read nor changed, so queries never perturb the simulation.
  struct Callback : btCollisionWorld::ContactResultCallback {
    double distance = 0.0;
    bool hit = false;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      hit = hit || cp.getDistance() < distance;
      return 0;
    }
  };
  btCollisionWorld* cw = impl_->phys->world.get();
  const auto& objects = cw->getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    if (!impl_->Matches(objects[i], a)) continue;
    for (int k = 0; k < objects.size(); ++k) {
      if (k == i || !impl_->Matches(objects[k], b)) continue;
      Callback cb;
      cb.distance = distance;
      cb.m_closestDistanceThreshold = std::max(distance, 0.0);
      cw->contactPairTest(objects[i], objects[k], cb);
      if (cb.hit) return true;
    }
  }
  return false;
}

// State layout: [time, q (movable joints in Bullet link order), qd (same), q_cmd (arm dof),
// tcp target (xyz, rotation matrix row-major), finger target and command, per object: xyz,
// rotation matrix row-major, linear velocity, angular velocity, activation state, deactivation
// time; per articulated object: q, qd]. Rotations are stored as matrices (what Bullet and the
// controller hold), so a round trip is exact.
namespace {
constexpr int kPoseSize = 12;
constexpr int kObjectStateSize = kPoseSize + 6 + 2;  // + activation state, deactivation time

void PushPose(std::vector<double>& out, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  for (int k = 0; k < 3; ++k) out.push_back(p[k]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(R(r, c));
  }
}

core::Pose ReadPose(std::span<const double> s) {
  core::Pose X = core::Pose::Identity();
  X.translation() = Eigen::Vector3d(s[0], s[1], s[2]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = s[3 + 3 * r + c];
  }
  return X;
}
}  // namespace

int WorldModel::state_size() const {
  const int n = static_cast<int>(impl_->layout.movable_joints.size());
  int articulated = 0;
  for (const auto& a : impl_->articulated) {
    articulated += 2 * static_cast<int>(a.layout.movable_joints.size());
  }
  return 1 + 2 * n + impl_->arm.dof() + kPoseSize + 2 + kObjectStateSize * num_objects() +
         articulated;
}

int World::state_size() const { return model().state_size(); }

std::vector<double> World::GetState() const {
  const Impl& s = *impl_;
  std::vector<double> out;
  out.reserve(state_size());
  out.push_back(s.time);
  const int n = static_cast<int>(s.layout.movable_joints.size());
  for (int b = 0; b < n; ++b) out.push_back(s.phys->robot->getJointPos(b));
  for (int b = 0; b < n; ++b) out.push_back(s.phys->robot->getJointVel(b));
  for (int k = 0; k < s.arm.dof(); ++k) out.push_back(s.q_cmd[k]);
  PushPose(out, s.tcp_target.translation(), s.tcp_target.linear());
  out.push_back(s.finger_target);
  out.push_back(s.finger_cmd);
  for (const auto& o : s.phys->objects) {
    const core::Pose X = FromBt(o->getWorldTransform());
    PushPose(out, X.translation(), X.linear());
    const btVector3 v = o->getLinearVelocity(), w = o->getAngularVelocity();
    for (double x : {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}) out.push_back(x);
    out.push_back(o->getActivationState());
    out.push_back(o->getDeactivationTime());
  }
  for (const auto& a : s.phys->articulated) {
    for (int b = 0; b < a->getNumLinks(); ++b) out.push_back(a->getJointPos(b));
    for (int b = 0; b < a->getNumLinks(); ++b) out.push_back(a->getJointVel(b));
  }
  return out;
}

void World::SetState(std::span<const double> state) {
  if (static_cast<int>(state.size()) != state_size()) {
    throw InputError("state has " + std::to_string(state.size()) + " values, this world needs " +
                     std::to_string(state_size()));
  }
  Impl& s = *impl_;
  const size_t objects_at = 1 + 2 * s.layout.movable_joints.size() + s.arm.dof() + kPoseSize + 2;
  s.start_object_poses.clear();
  for (int o = 0; o < num_objects(); ++o) {
    s.start_object_poses.push_back(
        ReadPose(state.subspan(objects_at + static_cast<size_t>(o) * kObjectStateSize, kPoseSize)));
  }
  s.Reset();
  s.start_object_poses.clear();
  size_t i = 0;
  s.time = state[i++];
  const int n = static_cast<int>(s.layout.movable_joints.size());
  for (int b = 0; b < n; ++b) s.phys->robot->setJointPos(b, state[i++]);
  for (int b = 0; b < n; ++b) s.phys->robot->setJointVel(b, state[i++]);
  for (int k = 0; k < s.arm.dof(); ++k) s.q_cmd[k] = state[i++];
  s.tcp_target = ReadPose(state.subspan(i, kPoseSize));
  i += kPoseSize;
  s.finger_target = state[i++];
  s.finger_cmd = state[i++];
  for (auto& o : s.phys->objects) {
    o->setWorldTransform(ToBt(ReadPose(state.subspan(i, kPoseSize))));
    i += kPoseSize;
    o->setLinearVelocity(btVector3(state[i], state[i + 1], state[i + 2]));
    o->setAngularVelocity(btVector3(state[i + 3], state[i + 4], state[i + 5]));
    o->forceActivationState(static_cast<int>(state[i + 6]));
    o->setDeactivationTime(state[i + 7]);
    s.phys->world->updateSingleAabb(o.get());
    i += 8;
  }
  for (auto& a : s.phys->articulated) {
    for (int b = 0; b < a->getNumLinks(); ++b) a->setJointPos(b, state[i++]);
    for (int b = 0; b < a->getNumLinks(); ++b) a->setJointVel(b, state[i++]);
  }
  s.ApplyTargets(s.q_cmd, Eigen::VectorXd::Zero(s.arm.dof()));
  s.SyncColliders();
}

namespace {

void AppendLinkVisuals(const RobotModel& m, int segment, const std::string& prefix,
                       std::vector<core::VisualShape>& out) {
  for (const auto& link : m.links) {
    for (const auto& v : link.visuals) {
      core::VisualShape shape;
      shape.kind = v.geometry.kind;
      shape.size = v.geometry.size;
      shape.mesh_path = v.geometry.mesh_path;
      shape.mesh_scale = v.geometry.mesh_scale;
      shape.rgba = v.rgba;
      shape.segment_id = segment;
      shape.name = prefix + link.name;
      out.push_back(shape);
    }
  }
}

// World poses of the visuals AppendLinkVisuals lists, in the same order.
void AppendLinkPoses(const RobotModel& m, const RobotLayout& layout, const btMultiBody& mb,
                     std::vector<core::Pose>& out) {
  std::vector<core::Pose> bodies(layout.bodies.size());
  for (size_t b = 0; b < bodies.size(); ++b) {
    bodies[b] = BodyPoseOf(&mb, static_cast<int>(b) - 1);
  }
  for (size_t l = 0; l < m.links.size(); ++l) {
    const core::Pose X_WL = bodies[layout.links[l].body + 1] * layout.links[l].X_BL;
    for (const auto& v : m.links[l].visuals) out.push_back(X_WL * v.X_LG);
  }
}

}  // namespace

core::VisualModel WorldModel::VisualModel() const {
  const Impl& s = *impl_;
  core::VisualModel out;
  core::VisualShape table;
  table.kind = core::ShapeKind::kBox;
  table.size = s.spec.table.size;
  table.rgba = s.spec.table.rgba;
  table.segment_id = kTableSegment;
  table.name = "table";
  out.shapes.push_back(table);
  AppendLinkVisuals(s.model, kRobotSegment, "robot/", out.shapes);
  for (size_t i = 0; i < s.spec.objects.size(); ++i) {
    for (const auto& p : s.object_geometry[i].pieces) {
      core::VisualShape shape;
      shape.kind = p.kind;
      shape.size = p.size;
      shape.rgba = s.spec.objects[i].rgba;
      shape.segment_id = kFirstObjectSegment + static_cast<int>(i);
      shape.name = s.spec.objects[i].name;
      out.shapes.push_back(shape);
    }
  }
  for (size_t i = 0; i < s.articulated.size(); ++i) {
    AppendLinkVisuals(s.articulated[i].model,
                      kFirstObjectSegment + num_objects() + static_cast<int>(i),
                      s.spec.articulated[i].name + "/", out.shapes);
  }
  return out;
}

core::VisualFrame World::VisualFrame() const {
  const Impl& s = *impl_;
  core::VisualFrame out;
  core::Pose X_table = core::Pose::Identity();
  X_table.translation() = s.spec.table.center;
  out.X_WS.push_back(X_table);
  AppendLinkPoses(s.model, s.layout, *s.phys->robot, out.X_WS);
  for (size_t i = 0; i < s.spec.objects.size(); ++i) {
    const core::Pose X_WO = ObjectPose(static_cast<int>(i));
    for (const auto& p : s.object_geometry[i].pieces) out.X_WS.push_back(X_WO * p.X_OP);
  }
  for (size_t i = 0; i < s.articulated.size(); ++i) {
    AppendLinkPoses(s.articulated[i].model, s.articulated[i].layout, *s.phys->articulated[i],
                    out.X_WS);
  }
  return out;
}

}  // namespace axisbench::sim
