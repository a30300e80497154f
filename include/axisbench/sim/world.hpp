#pragma once
// The simulated scene: a UR5e + gripper on a table with task objects, in Bullet (hidden
// behind this interface), with Cartesian delta control as DESIGN.md specifies. Model apart
// from data, as MuJoCo splits mjModel from mjData: a WorldModel is what is loaded once (the
// robot's URDF, its meshes and kinematics, the table, the object kinds and the articulated
// objects' URDFs), immutable and shared (shared_ptr<const WorldModel>) by every episode of a
// process; a World is one episode's data (the Bullet dynamics world, its bodies and the
// controller), built from a model and a Placement of its things.

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "axisbench/core/se3.hpp"
#include "axisbench/core/visual.hpp"
#include "axisbench/sim/kinematics.hpp"
#include "axisbench/sim/objects.hpp"
#include "axisbench/sim/urdf.hpp"

namespace axisbench::sim {

struct PhysicsConfig {
  double physics_hz = 500.0;  // Bullet substep rate
  double control_hz = 10.0;   // policy action rate; physics_hz / control_hz must be an integer
  int solver_iterations = 50;
  double gravity = 9.81;  // m/s^2 along -z
  // An object slower than both for 2 s sleeps until touched (m/s, rad/s).
  double sleep_linear_velocity = 0.005;
  double sleep_angular_velocity = 0.02;
};

struct TableSpec {
  Eigen::Vector3d center = Eigen::Vector3d(0.45, 0.0, -0.025);  // box centre, m
  Eigen::Vector3d size = Eigen::Vector3d(1.1, 1.2, 0.05);       // full extents, m
  double friction = 0.8;
  Eigen::Vector4f rgba = Eigen::Vector4f(0.62f, 0.50f, 0.38f, 1.0f);
  double top_z() const { return center.z() + 0.5 * size.z(); }
};

struct ControlConfig {
  std::string tcp_link = "tcp";
  std::string finger_joint = "left_finger_joint";  // the master finger; others mimic it
  // Home joint positions (rad): TCP at (0.45, 0, 0.25) m, pointing down, fingers closing
  // along the world y axis, wrist camera on the robot side looking forward.
  std::vector<double> home_q = {2.840861371, -1.679826809, 1.965109767,
                                -1.856079291, -1.570796323, 1.270065042};
  double max_translation_per_step = 0.05;  // m, norm of [dx, dy, dz] is clipped to this
  double max_rotation_per_step = 0.5;      // rad, norm of [droll, dpitch, dyaw] clipped
  double motor_position_gain = 1.0;        // Bullet motor kp (fraction of error per substep)
  double motor_velocity_gain = 1.0;        // Bullet motor kd
  double mimic_erp = 0.2;                  // position error corrected per substep, mimic joints
  double mimic_max_force = 1000.0;         // N or N m the mimic coupling may apply
  double finger_friction = 1.2;            // pad friction coefficient
  double link_friction = 0.5;              // other robot links
  IkOptions ik;                            // per control step (seeded by the last target)
};

// A fixed-base URDF multibody standing on the table (a cabinet with a drawer, say). Its base
// frame's xy and yaw on the table are the episode's (Placement::articulated).
struct ArticulatedSpec {
  std::string name;
  std::filesystem::path urdf;  // resolved by ResolveResource; meshes collide as convex hulls
  double z = 0.0;              // base frame height above the table top, m
  double friction = 0.8;       // contact friction of its links
  double joint_friction = 1.0;  // Coulomb friction on every movable joint, N or N m
};

// What a WorldModel is built from: no per-episode poses (those are a Placement's).
struct WorldSpec {
  std::filesystem::path robot_urdf = "robots/ur5e_rg2.urdf";  // resolved by ResolveResource
  PhysicsConfig physics;
  ControlConfig control;
  TableSpec table;
  std::vector<ObjectSpec> objects;
  std::vector<ArticulatedSpec> articulated;
};

// One episode's initial placement of a world's things on the table top: objects rest there
// (RestingPose), articulated bases stand there at their spec's height.
struct Placement {
  std::vector<PlanarPose> objects;      // one per WorldSpec::objects, same order
  std::vector<PlanarPose> articulated;  // one per WorldSpec::articulated, same order
};

// [dx, dy, dz, droll, dpitch, dyaw, gripper]: TCP displacement (m) and rotation increment
// (axis-angle, rad) about base-frame axes, gripper in [-1 open, +1 closed].
using Action = Eigen::Matrix<double, 7, 1>;

// Something that can touch something else.
struct BodyRef {
  enum class Kind { kTable, kObject, kRobotLink, kGripper, kArticulated };
  Kind kind = Kind::kTable;
  int index = -1;  // object index or robot link index (model.links)
  static BodyRef Table() { return {Kind::kTable, -1}; }
  static BodyRef Object(int i) { return {Kind::kObject, i}; }
  static BodyRef RobotLink(int i) { return {Kind::kRobotLink, i}; }
  static BodyRef Gripper() { return {Kind::kGripper, -1}; }  // any link of the gripper
  static BodyRef Articulated(int i) { return {Kind::kArticulated, i}; }  // any of its links
};

// Segmentation ids used in WorldModel::VisualModel(): 1 table, 2 robot, 3 + i object i, then one
// per articulated object (3 + num_objects + i).
inline constexpr int kTableSegment = 1;
inline constexpr int kRobotSegment = 2;
inline constexpr int kFirstObjectSegment = 3;

// The immutable part of a world: built once per process (a worker) and shared by its
// episodes. Building it parses the robot's URDF and each articulated object's URDF, loads their
// collision meshes, sets up the arm's kinematics and each object's geometry; nothing of that is
// repeated per episode.
class WorldModel {
 public:
  // Throws InputError for bad specs (rates, home_q, unknown links or joints, duplicate object
  // names, a bad URDF or mesh).
  explicit WorldModel(WorldSpec spec);
  ~WorldModel();
  WorldModel(const WorldModel&) = delete;
  WorldModel& operator=(const WorldModel&) = delete;

  const WorldSpec& spec() const;
  const RobotModel& robot_model() const;
  const ArmKinematics& arm() const;  // base -> tcp chain, for FK/IK
  double control_period() const;     // s
  int substeps_per_control() const;

  int num_objects() const;
  int ObjectIndex(const std::string& name) const;  // throws InputError if unknown
  const ObjectGeometry& object_geometry(int i) const;
  int num_articulated() const;
  int ArticulatedIndex(const std::string& name) const;  // throws InputError if unknown
  const RobotModel& articulated_model(int i) const;

  int state_size() const;  // of World::GetState

  // The visual model the renderer draws (shapes, colours, segment ids; World::VisualFrame
  // gives their poses, in the same order).
  core::VisualModel VisualModel() const;

 private:
  friend class World;
  struct Impl;
  std::unique_ptr<const Impl> impl_;
};

class World {
 public:
  // An episode of `model` with its things where `placement` puts them, in its reset state.
  // Throws InputError if the placement's counts differ from the model's objects and
  // articulated objects.
  World(std::shared_ptr<const WorldModel> model, Placement placement);
  // A one-off world with a model of its own (a test, `axisbench info`); the episodes of a
  // process share one WorldModel instead.
  explicit World(WorldSpec spec, Placement placement = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const WorldModel& model() const;
  const std::shared_ptr<const WorldModel>& shared_model() const;
  const Placement& placement() const;  // of the last Reset
  // The model's, for convenience.
  const WorldSpec& spec() const;
  const RobotModel& robot_model() const;
  const ArmKinematics& arm() const;  // base -> tcp chain, for FK/IK
  double time() const;               // simulated seconds since Reset
  double control_period() const;     // s
  int substeps_per_control() const;

  // A fresh physics world: robot at home with zero velocity and open gripper, objects resting
  // where the placement puts them, time 0. Nothing of earlier episodes survives (contact
  // caches, warm starts included), so each episode is independent of those before it: a
  // world reset to a placement steps bit for bit as a new World of that placement.
  void Reset();
  void Reset(Placement placement);  // to a new placement (same checks as the constructor)

  // One control period: the action moves the TCP target, IK turns it into joint targets that
  // the motors track over substeps_per_control() physics steps. Throws Error for a
  // non-finite action.
  void Step(const Action& action);

  // Advances the physics holding the current joint and gripper targets.
  void StepPhysics(int substeps);

  // Robot state (measured).
  Eigen::VectorXd ArmPositions() const;   // rad, arm().dof()
  Eigen::VectorXd ArmVelocities() const;  // rad/s
  Eigen::Vector2d FingerPositions() const;  // m: master, follower (opening = sum)
  core::Pose TcpPose() const;
  core::Pose TcpTarget() const;  // the commanded TCP pose
  core::Pose LinkPose(const std::string& link) const;  // any URDF link, e.g. "wrist_camera"

  // Teleports the arm (zero velocity); targets follow so the arm holds there.
  void SetArmPositions(const Eigen::VectorXd& q);

  // Objects.
  int num_objects() const;
  int ObjectIndex(const std::string& name) const;  // throws InputError if unknown
  core::Pose ObjectPose(int i) const;              // body frame (centre of mass) in world
  Eigen::Vector3d ObjectLinearVelocity(int i) const;
  void SetObjectPose(int i, const core::Pose& X_WO);  // zero velocity
  const ObjectGeometry& object_geometry(int i) const;

  // Articulated objects.
  int num_articulated() const;
  int ArticulatedIndex(const std::string& name) const;  // throws InputError if unknown
  double ArticulatedJointPosition(int i, const std::string& joint) const;  // rad or m
  void SetArticulatedJointPosition(int i, const std::string& joint, double q);  // zero velocity
  core::Pose ArticulatedLinkPose(int i, const std::string& link) const;
  const RobotModel& articulated_model(int i) const;

  // True if a and b have a contact point closer than `distance` (m, negative = penetrating).
  bool Touching(BodyRef a, BodyRef b, double distance = 1e-3) const;

  // Full simulator state: time, joint positions and velocities, controller targets, object
  // poses and velocities (articulated bases are placement()'s). SetState rebuilds the physics
  // world (as Reset) and applies it, so a state restored at an episode's start replays exactly.
  std::vector<double> GetState() const;
  void SetState(std::span<const double> state);
  int state_size() const;

  // World poses of the shapes of model().VisualModel(), in its order, for the renderer.
  core::VisualFrame VisualFrame() const;

 private:
  friend struct BenchAccess;  // src/sim/bench_access.hpp: `bench physics` only
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace axisbench::sim
