#include "axisbench/sim/world.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/sim/motion.hpp"
#include "sim/grasp_lift.hpp"

namespace axisbench::sim {
namespace {

constexpr double kLineTolerance = 0.005;   // m, tracking of a straight Cartesian move
constexpr double kHoldDrift = 0.001;       // m, over 10 s of holding
constexpr double kSlipTolerance = 0.005;   // m, object relative to the gripper while held
constexpr double kLiftTolerance = 0.01;    // m, lift achieved vs commanded

// An object and where the scene puts it.
struct Placed {
  ObjectSpec spec;
  PlanarPose at;
};

Placed Cube() {
  Placed o;
  o.spec.name = "cube";
  o.spec.shape = ObjectShape::kBox;
  o.spec.size = Eigen::Vector3d::Constant(0.04);
  o.spec.mass = 0.1;
  o.at.xy = Eigen::Vector2d(0.5, 0.05);
  return o;
}

Placed Cylinder() {
  Placed o;
  o.spec.name = "can";
  o.spec.shape = ObjectShape::kCylinder;
  o.spec.size = Eigen::Vector3d(0.03, 0.03, 0.08);  // 6 cm diameter, 8 cm tall
  o.spec.mass = 0.15;
  o.at.xy = Eigen::Vector2d(0.45, -0.1);
  return o;
}

// A world spec and one placement of its things.
struct Scene {
  WorldSpec spec;
  Placement placement;
};

Scene SceneWith(std::vector<Placed> objects) {
  Scene scene;
  for (const Placed& o : objects) {
    scene.spec.objects.push_back(o.spec);
    scene.placement.objects.push_back(o.at);
  }
  return scene;
}

World Make(const Scene& scene) { return World(scene.spec, scene.placement); }

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

TEST(WorldTest, HomeIsAboveTheTablePointingDown) {
  World w = Make(SceneWith({}));
  const core::Pose X = w.TcpPose();
  constexpr double kHomeTol = 1e-5;  // m: home_q is stored to 1e-9 rad
  EXPECT_NEAR(X.translation().x(), 0.45, kHomeTol);
  EXPECT_NEAR(X.translation().y(), 0.0, kHomeTol);
  EXPECT_NEAR(X.translation().z(), 0.25, kHomeTol);
  EXPECT_NEAR(X.linear().col(2).z(), -1.0, 1e-9);
  EXPECT_NEAR(w.FingerPositions().sum(), 0.110, 1e-9);  // open: 110 mm
}

TEST(WorldTest, StraightCartesianMoveStaysOnTheLine) {
  World w = Make(SceneWith({}));
  HoldFor(w, 5, -1.0);
  const Eigen::Vector3d a = w.TcpPose().translation();
  const Eigen::Vector3d b = a + Eigen::Vector3d(0.12, 0.16, 0.0);  // 20 cm, diagonal
  double worst = 0.0;
  for (int i = 0; i < 10; ++i) {  // 2 cm per 0.1 s step
    Action act = Action::Zero();
    act.head<3>() = (b - a) / 10.0;
    act[6] = -1.0;
    w.Step(act);
    worst = std::max(worst, DistanceToSegment(w.TcpPose().translation(), a, b));
  }
  HoldFor(w, 5, -1.0);
  worst = std::max(worst, DistanceToSegment(w.TcpPose().translation(), a, b));
  EXPECT_LT(worst, kLineTolerance);
  EXPECT_LT((w.TcpPose().translation() - b).norm(), kLineTolerance);
}

TEST(WorldTest, HeldPoseDriftsLessThanAMillimetreOverTenSeconds) {
  World w = Make(SceneWith({}));
  HoldFor(w, 5, -1.0);
  const core::Pose X0 = w.TcpPose();
  double worst = 0.0;
  for (int i = 0; i < 100; ++i) {  // 10 s at 10 Hz
    HoldFor(w, 1, -1.0);
    worst = std::max(worst, (w.TcpPose().translation() - X0.translation()).norm());
  }
  EXPECT_LT(worst, kHoldDrift);
  EXPECT_NEAR(w.time(), 10.5, 1e-9);
}

void ExpectGraspHolds(const Placed& object) {
  World w = Make(SceneWith({object}));
  EXPECT_FALSE(w.Touching(BodyRef::Object(0), BodyRef::Gripper()));
  EXPECT_TRUE(w.Touching(BodyRef::Object(0), BodyRef::Table()));
  const GraspLiftReport r = RunGraspLift(w, 0);
  std::string log;
  for (const auto& line : r.log) log += line + "\n";
  EXPECT_TRUE(r.contact) << log;
  EXPECT_NEAR(r.lifted, 0.20, kLiftTolerance) << log;
  EXPECT_LT(r.max_slip, kSlipTolerance) << log;
  // The mimic coupling keeps the fingers symmetric while they squeeze.
  constexpr double kMimicTolerance = 5e-4;  // m
  EXPECT_NEAR(r.finger_positions.x(), r.finger_positions.y(), kMimicTolerance) << log;
  // With the gripper open at 20 cm the object falls back to the table.
  EXPECT_GT(r.fell_after_open, 0.15) << log;
}

TEST(WorldTest, CubeGraspHoldsWhileLiftedAndFallsWhenOpened) { ExpectGraspHolds(Cube()); }
TEST(WorldTest, CylinderGraspHoldsWhileLiftedAndFallsWhenOpened) { ExpectGraspHolds(Cylinder()); }

TEST(WorldTest, ObjectAsleepAfterRestingWakesWhenGrasped) {
  World w = Make(SceneWith({Cube()}));
  HoldFor(w, 40, -1.0);  // 4 s at rest: past the 2 s sleep delay
  const auto before = w.GetState();
  const GraspLiftReport r = RunGraspLift(w, 0);
  EXPECT_NEAR(r.lifted, 0.20, kLiftTolerance);
  // The restored sleeping state continues as the original did (a restore starts from cold
  // contact caches, so agreement is physical, not bitwise).
  constexpr double kColdRestartTolerance = 1e-6;  // m
  World other = Make(SceneWith({Cube()}));
  other.SetState(before);
  EXPECT_NEAR(RunGraspLift(other, 0).lifted, r.lifted, kColdRestartTolerance);
}

TEST(WorldTest, OpenGripperDoesNotLift) {
  World w = Make(SceneWith({Cube()}));
  const Eigen::Vector3d p0 = w.ObjectPose(0).translation();
  MoveTcpTo(w, p0 + Eigen::Vector3d(0, 0, 0.1), -1.0, 0.02, 0.002, 100);
  MoveTcpTo(w, p0, -1.0, 0.01, 0.002, 100);
  MoveTcpTo(w, p0 + Eigen::Vector3d(0, 0, 0.2), -1.0, 0.02, 0.002, 100);
  EXPECT_LT(w.ObjectPose(0).translation().z() - p0.z(), 0.005);
}

// A seeded sequence of random actions with gripper toggles, from the reset state.
std::vector<double> Rollout(World& w, uint64_t seed, int steps) {
  core::Rng rng(seed);
  for (int i = 0; i < steps; ++i) {
    Action a;
    for (int k = 0; k < 3; ++k) a[k] = rng.Uniform(-0.02, 0.02);
    for (int k = 3; k < 6; ++k) a[k] = rng.Uniform(-0.05, 0.05);
    a[6] = rng.Uniform(-1.0, 1.0);
    w.Step(a);
  }
  return w.GetState();
}

Scene DeterminismScene() { return SceneWith({Cube(), Cylinder()}); }

TEST(WorldTest, SameActionsGiveBitIdenticalStatesInOneProcess) {
  World a = Make(DeterminismScene()), b = Make(DeterminismScene());
  const auto sa = Rollout(a, 3, 40), sb = Rollout(b, 3, 40);
  EXPECT_EQ(sa, sb);
  // Reset makes the next episode independent of the previous one.
  Rollout(a, 99, 25);
  a.Reset();
  World fresh = Make(DeterminismScene());
  EXPECT_EQ(Rollout(a, 5, 30), Rollout(fresh, 5, 30));
}

TEST(WorldTest, RestoredStateReplaysBitForBit) {
  World w = Make(DeterminismScene());
  Rollout(w, 8, 15);
  const auto mid = w.GetState();
  ASSERT_EQ(static_cast<int>(mid.size()), w.state_size());
  w.SetState(mid);
  const auto first = Rollout(w, 9, 20);
  World other = Make(DeterminismScene());
  other.SetState(mid);
  EXPECT_EQ(other.GetState(), mid);
  EXPECT_EQ(Rollout(other, 9, 20), first);
}

TEST(WorldTest, AFreshWorldAndOneRestoredToItsStateStepIdentically) {
  World fresh = Make(DeterminismScene());
  Scene elsewhere = DeterminismScene();
  elsewhere.placement.objects[0].xy = {0.6, -0.2};
  World restored = Make(elsewhere);
  restored.SetState(fresh.GetState());
  ASSERT_EQ(restored.GetState(), fresh.GetState());
  EXPECT_EQ(Rollout(restored, 4, 30), Rollout(fresh, 4, 30));
}

// Writes the final state of a fixed rollout to $AXB_ROLLOUT_OUT; run by the test below in
// fresh processes. Skipped when run directly.
TEST(WorldTest, WriteRolloutState) {
  const char* out = std::getenv("AXB_ROLLOUT_OUT");
  if (out == nullptr) GTEST_SKIP() << "helper for SameActionsGiveBitIdenticalStatesAcrossProcesses";
  World w = Make(DeterminismScene());
  const auto s = Rollout(w, 21, 30);
  std::ofstream(out, std::ios::binary)
      .write(reinterpret_cast<const char*>(s.data()), static_cast<std::streamsize>(s.size() * 8));
}

std::string RunRolloutProcess(const std::filesystem::path& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("AXB_ROLLOUT_OUT", out.c_str(), 1);
    execl("/proc/self/exe", "sim_test", "--gtest_filter=WorldTest.WriteRolloutState",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream in(out, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(WorldTest, SameActionsGiveBitIdenticalStatesAcrossProcesses) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string a = RunRolloutProcess(dir / ("axb_rollout_a_" + std::to_string(getpid())));
  const std::string b = RunRolloutProcess(dir / ("axb_rollout_b_" + std::to_string(getpid())));
  World w = Make(DeterminismScene());
  const auto s = Rollout(w, 21, 30);
  const std::string here(reinterpret_cast<const char*>(s.data()), s.size() * 8);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, here);
}

TEST(WorldTest, FingersCloseNoFasterThanTheirSpeedLimit) {
  constexpr double kSpeedLimit = 0.15;  // m/s, the finger joints' URDF velocity
  constexpr double kStepTol = 1e-6;     // m
  World w = Make(SceneWith({}));
  Action close = Action::Zero();
  close[6] = 1.0;
  const double before = w.FingerPositions().x();
  w.Step(close);
  const double moved = before - w.FingerPositions().x();
  EXPECT_GT(moved, 0.5 * kSpeedLimit * w.control_period());
  EXPECT_LT(moved, kSpeedLimit * w.control_period() + kStepTol);
  HoldFor(w, 5, 1.0);  // 0.5 s more: fully closed
  EXPECT_NEAR(w.FingerPositions().x(), 0.0, 1e-4);
}

TEST(WorldTest, NonFiniteActionIsRefused) {
  World w = Make(SceneWith({}));
  Action a = Action::Zero();
  a[2] = std::nan("");
  EXPECT_THROW(w.Step(a), Error);
}

TEST(WorldTest, PerStepDisplacementIsClippedByConfig) {
  Scene scene = SceneWith({});
  scene.spec.control.max_translation_per_step = 0.01;
  World w = Make(scene);
  const Eigen::Vector3d p0 = w.TcpTarget().translation();
  Action a = Action::Zero();
  a[0] = 0.05;
  w.Step(a);
  EXPECT_NEAR((w.TcpTarget().translation() - p0).norm(), 0.01, 1e-12);
}

}  // namespace
}  // namespace axisbench::sim

namespace axisbench::sim {
namespace {

Scene CabinetScene(double cube_x) {
  Placed cube = Cube();
  cube.at.xy = {cube_x, 0.2};
  Scene scene = SceneWith({cube});
  ArticulatedSpec cab;
  cab.name = "cabinet";
  cab.urdf = std::string(AXISBENCH_TEST_DATA_DIR) + "/sim/data/cabinet_test.urdf";
  scene.spec.articulated = {cab};
  scene.placement.articulated = {PlanarPose{{0.7, 0.2}, 0.0}};
  return scene;
}

TEST(ArticulatedTest, MeshHullSupportsAnObjectAndTheDrawerSlides) {
  constexpr double kRestTolerance = 0.002;  // m: hull margin plus contact penetration
  World w = Make(CabinetScene(0.7));
  // Lift the cube above the cabinet (a 0.2 m tall mesh-collision box) and drop it.
  core::Pose X = w.ObjectPose(0);
  X.translation().z() = 0.3;
  w.SetObjectPose(0, X);
  w.StepPhysics(500);  // 1 s
  EXPECT_NEAR(w.ObjectPose(0).translation().z(), 0.2 + 0.02, kRestTolerance);
  EXPECT_TRUE(w.Touching(BodyRef::Object(0), BodyRef::Articulated(0)));

  EXPECT_NEAR(w.ArticulatedJointPosition(0, "drawer_joint"), 0.0, 1e-9);
  w.SetArticulatedJointPosition(0, "drawer_joint", 0.08);
  const double before = w.ArticulatedLinkPose(0, "drawer").translation().x();
  EXPECT_NEAR(before, 0.7 - 0.11 - 0.08, 1e-9);  // the drawer opens toward the robot (-x)
  w.StepPhysics(50);
  EXPECT_NEAR(w.ArticulatedJointPosition(0, "drawer_joint"), 0.08, 1e-6);  // stays where set
}

TEST(ArticulatedTest, StateIncludesArticulatedJoints) {
  World w = Make(CabinetScene(0.5));
  w.SetArticulatedJointPosition(0, "drawer_joint", 0.05);
  const auto state = w.GetState();
  World other = Make(CabinetScene(0.5));
  other.SetState(state);
  EXPECT_EQ(other.ArticulatedJointPosition(0, "drawer_joint"), 0.05);
  EXPECT_EQ(other.GetState(), state);
}

TEST(ArticulatedTest, VisualSnapshotCoversEveryShapeOnce) {
  World w = Make(CabinetScene(0.5));
  const auto model = w.model().VisualModel();
  const auto frame = w.VisualFrame();
  ASSERT_EQ(model.shapes.size(), frame.X_WS.size());
  int cabinet_shapes = 0;
  for (const auto& s : model.shapes) {
    cabinet_shapes += s.segment_id == kFirstObjectSegment + 1;
  }
  EXPECT_EQ(cabinet_shapes, 2);
  EXPECT_EQ(model.shapes.front().segment_id, kTableSegment);
}

// Model apart from data: one WorldModel serves many episodes, each its own World.
TEST(WorldModelTest, EpisodesOfASharedModelStepAsOneOffWorlds) {
  const Scene scene = DeterminismScene();
  const auto model = std::make_shared<const WorldModel>(scene.spec);
  World a(model, scene.placement), b(model, scene.placement);
  EXPECT_EQ(&a.model(), &b.model());
  World one_off = Make(scene);
  const auto s = Rollout(a, 3, 40);
  EXPECT_EQ(Rollout(b, 3, 40), s);
  EXPECT_EQ(Rollout(one_off, 3, 40), s);
}

TEST(WorldModelTest, ResetToAPlacementStepsAsAFreshWorldOfIt) {
  const Scene scene = DeterminismScene();
  Scene elsewhere = scene;
  elsewhere.placement.objects[0].xy = {0.6, -0.2};
  elsewhere.placement.objects[1].yaw = 0.7;  // rad
  const auto model = std::make_shared<const WorldModel>(scene.spec);
  World w(model, scene.placement);
  Rollout(w, 99, 25);
  w.Reset(elsewhere.placement);
  EXPECT_EQ(w.placement().objects[0].xy, elsewhere.placement.objects[0].xy);
  World fresh = Make(elsewhere);
  EXPECT_EQ(w.GetState(), fresh.GetState());
  EXPECT_EQ(Rollout(w, 5, 30), Rollout(fresh, 5, 30));
}

TEST(WorldModelTest, ThePlacementMustPlaceEveryThing) {
  const Scene scene = DeterminismScene();
  const auto model = std::make_shared<const WorldModel>(scene.spec);
  Placement short_one = scene.placement;
  short_one.objects.pop_back();
  EXPECT_THROW(World(model, short_one), InputError);
  World w(model, scene.placement);
  EXPECT_THROW(w.Reset(short_one), InputError);
  Placement extra = scene.placement;
  extra.articulated.push_back({});
  EXPECT_THROW(World(model, extra), InputError);
}

TEST(WorldModelTest, TheUrdfsAreParsedOncePerModel) {
  const std::filesystem::path robot = core::ResolveResource(WorldSpec().robot_urdf);
  const std::filesystem::path cabinet =
      std::string(AXISBENCH_TEST_DATA_DIR) + "/sim/data/cabinet_test.urdf";
  const Scene scene = CabinetScene(0.5);
  const int robot_before = UrdfParseCount(robot), cabinet_before = UrdfParseCount(cabinet);
  const auto model = std::make_shared<const WorldModel>(scene.spec);
  EXPECT_EQ(UrdfParseCount(robot), robot_before + 1);
  EXPECT_EQ(UrdfParseCount(cabinet), cabinet_before + 1);
  for (int episode = 0; episode < 3; ++episode) {
    World w(model, scene.placement);
    w.Step(Action::Zero());
    w.SetState(w.GetState());
    w.Reset();
  }
  EXPECT_EQ(UrdfParseCount(robot), robot_before + 1);
  EXPECT_EQ(UrdfParseCount(cabinet), cabinet_before + 1);
}

}  // namespace
}  // namespace axisbench::sim
