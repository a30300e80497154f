// Task stages on real Bullet worlds: the stage predicates true and false on hand-placed scenes,
// every shipped task's stage file, the scripted expert reaching every stage in order, the zero
// policy reaching none, a stage held at reset not credited, a grasp let go, and bad stage files.
#include "axisbench/task/stages.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/task/predicates.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using testing::Shipped;
using testing::TasksDir;

// Distances below are set a centimetre either side of the measured one: far above Bullet's and
// Eigen's rounding, well below any stage radius.
constexpr double kSideMargin = 0.01;  // m
constexpr uint64_t kSeed = 7;         // placement and expert seed of the expert episodes

sim::World DefaultWorld(const TaskSpec& task) {
  return sim::World(MakeWorldSpec(task), SimPlacement(task, DefaultPlacement(task)));
}

bool Holds(const SuccessSpec& spec, const sim::World& w) { return Success(spec, w); }

// The stage predicates' specs, as a stage file would give them.
SuccessSpec NearObject(const std::string& object, double radius) {
  TcpNearParams p;
  p.object = object;
  p.radius = radius;
  return MakeSuccess("tcp_near", p);
}
SuccessSpec NearLink(const std::string& articulated, const std::string& link, double radius) {
  TcpNearParams p;
  p.articulated = articulated;
  p.link = link;
  p.radius = radius;
  return MakeSuccess("tcp_near", p);
}
SuccessSpec GraspedObject(const std::string& object, bool off_table = true) {
  GraspedParams p;
  p.object = object;
  p.off_table = off_table;
  return MakeSuccess("grasped", p);
}
SuccessSpec OverTarget(const std::string& object, const std::string& target) {
  OverParams p;
  p.object = object;
  p.target = target;
  return MakeSuccess("over", p);
}
SuccessSpec ReleasedObject(const std::string& object) {
  ReleasedParams p;
  p.object = object;
  return MakeSuccess("released", p);
}

// The action that holds the TCP still with the gripper opening.
sim::Action OpenGripper() {
  sim::Action a = sim::Action::Zero();
  a[6] = -1.0;
  return a;
}

TEST(TcpNearTest, ObjectWithinRadiusOfTheTcp) {
  const TaskSpec task = Shipped("pick_up_bowl");
  sim::World w = DefaultWorld(task);
  const int bowl = w.ObjectIndex("bowl");
  // Teleport the bowl 5 cm straight below the TCP (it is not stepped: a pure geometry check).
  core::Pose X = w.ObjectPose(bowl);
  X.translation() = w.TcpPose().translation() - Eigen::Vector3d(0, 0, 0.05);
  w.SetObjectPose(bowl, X);
  EXPECT_TRUE(Holds(NearObject("bowl", 0.05 + kSideMargin), w));
  EXPECT_FALSE(Holds(NearObject("bowl", 0.05 - kSideMargin), w));
}

TEST(TcpNearTest, ArticulatedLinkOrigin) {
  const TaskSpec task = Shipped("open_drawer");
  const sim::World w = DefaultWorld(task);
  const double d = (w.TcpPose().translation() -
                    w.ArticulatedLinkPose(w.ArticulatedIndex("cabinet"), "handle").translation())
                       .norm();
  ASSERT_GT(d, 2 * kSideMargin) << "the TCP starts away from the handle";
  EXPECT_TRUE(Holds(NearLink("cabinet", "handle", d + kSideMargin), w));
  EXPECT_FALSE(Holds(NearLink("cabinet", "handle", d - kSideMargin), w));
}

TEST(OverTest, ObjectAboveTheTargetFootprint) {
  const TaskSpec task = Shipped("pick_place_bowl");
  sim::World w = DefaultWorld(task);
  const int bowl = w.ObjectIndex("bowl"), plate = w.ObjectIndex("plate");
  const SuccessSpec over = OverTarget("bowl", "plate");
  EXPECT_FALSE(Holds(over, w)) << "bowl and plate start apart";
  // 15 cm above the plate's centre (held in the air, not at rest on it): over, not placed.
  core::Pose X = w.ObjectPose(bowl);
  X.translation() = w.ObjectPose(plate).translation() + Eigen::Vector3d(0, 0, 0.15);
  w.SetObjectPose(bowl, X);
  EXPECT_TRUE(Holds(over, w));
  // Just beyond the plate's rim.
  const double rim = task.objects[plate].spec.size.x();
  X.translation().x() += rim + kSideMargin;
  w.SetObjectPose(bowl, X);
  EXPECT_FALSE(Holds(over, w));
}

// An expert episode of pick_up_bowl_lift run until the bowl is lifted: grasped and not
// released there; the gripper then opens and the bowl falls: released, no longer grasped.
TEST(GraspedTest, BothFingersOffTheTableThenLetGo) {
  const TaskSpec task = Shipped("pick_up_bowl_lift");
  sim::World w = DefaultWorld(task);
  const SuccessSpec grasped = GraspedObject("bowl");
  const SuccessSpec grasped_on_table = GraspedObject("bowl", /*off_table=*/false);
  const SuccessSpec released = ReleasedObject("bowl");
  EXPECT_FALSE(Holds(grasped, w));
  EXPECT_TRUE(Holds(released, w));
  const ExpertEpisode ep = RunExpertEpisode(task, w, kSeed, {.record_states = false});
  ASSERT_TRUE(ep.success) << "the expert lifts the bowl";
  EXPECT_TRUE(Holds(grasped, w));
  EXPECT_TRUE(Holds(grasped_on_table, w));
  EXPECT_FALSE(Holds(released, w));
  for (int t = 0; t < 15; ++t) w.Step(OpenGripper());  // open and wait 1.5 s
  EXPECT_FALSE(Holds(grasped, w));
  EXPECT_FALSE(Holds(grasped_on_table, w));
  EXPECT_TRUE(Holds(released, w));
}

// Before any grasp the bowl stands on the table untouched: off_table alone would not make it
// grasped, and without fingers on it neither form holds.
TEST(GraspedTest, AnUntouchedObjectIsNotGrasped) {
  const TaskSpec task = Shipped("pick_up_bowl");
  sim::World w = DefaultWorld(task);
  EXPECT_FALSE(Holds(GraspedObject("bowl", /*off_table=*/false), w));
  // Lift it into the air, still untouched.
  const int bowl = w.ObjectIndex("bowl");
  core::Pose X = w.ObjectPose(bowl);
  X.translation().z() += 0.1;
  w.SetObjectPose(bowl, X);
  EXPECT_FALSE(Holds(GraspedObject("bowl"), w));
}

// One episode with stages: `act` gives each step's action (the expert's when null).
struct StagedRun {
  StageTracker stages;
  SuccessTracker success;
};

template <typename Act>
void RunStaged(const TaskSpec& task, sim::World& w, StagedRun& run, int steps, Act act) {
  run.stages.Begin(w);
  for (int t = 0; t < steps; ++t) {
    w.Step(act(t));
    run.success.Update(w);
    run.stages.Update(w, run.success);
  }
  run.stages.Finish(w, run.success);
}

class ShippedStagesTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedStagesTest, TheExpertReachesEveryStageInOrder) {
  const TaskSpec task = Shipped(GetParam());
  const StageList list = LoadStages(task);
  ASSERT_EQ(list.source, TasksDir() / "stages" / (GetParam() + ".json"));
  ASSERT_GE(list.stages.size(), 2u);
  ASSERT_TRUE(list.stages.back().is_success);

  core::Rng rng = core::Rng::ForEpisode(kSeed, 0);
  const InitialPlacement placement = SampleInitialPlacement(task, rng);
  sim::World w(MakeWorldSpec(task), SimPlacement(task, placement));
  Expert expert(task, rng.NextU64());
  StagedRun run{StageTracker(task, list), SuccessTracker(task)};
  run.stages.Begin(w);
  int t = 0;
  for (; t < task.max_steps && !run.success.success(); ++t) {
    w.Step(expert.Act(w));
    run.success.Update(w);
    run.stages.Update(w, run.success);
  }
  run.stages.Finish(w, run.success);
  ASSERT_TRUE(run.success.success()) << "the expert succeeds (expert_test checks it widely)";
  int previous = 0;
  for (size_t k = 0; k < list.stages.size(); ++k) {
    const StageOutcome& o = run.stages.outcomes()[k];
    EXPECT_FALSE(o.at_reset) << list.stages[k].name << " held at reset";
    EXPECT_GE(o.first_step, previous) << list.stages[k].name << " reached out of order";
    previous = std::max(previous, o.first_step);
  }
  EXPECT_EQ(run.stages.furthest(), static_cast<int>(list.stages.size()) - 1);
  EXPECT_EQ(run.stages.outcomes().back().first_step, run.success.success_step());
  EXPECT_TRUE(run.stages.outcomes().back().at_end);
}

TEST_P(ShippedStagesTest, TheZeroPolicyReachesNone) {
  const TaskSpec task = Shipped(GetParam());
  const StageList list = LoadStages(task);
  sim::World w = DefaultWorld(task);
  StagedRun run{StageTracker(task, list), SuccessTracker(task)};
  constexpr int kZeroSteps = 30;  // 3 s: objects settle, nothing moves them
  RunStaged(task, w, run, kZeroSteps, [](int) { return sim::Action::Zero().eval(); });
  for (size_t k = 0; k < list.stages.size(); ++k) {
    EXPECT_EQ(run.stages.outcomes()[k].first_step, -1) << list.stages[k].name;
  }
  EXPECT_EQ(run.stages.furthest(), -1);
  EXPECT_TRUE(run.stages.ToJson()["furthest_stage"].is_null());
}

INSTANTIATE_TEST_SUITE_P(Tasks, ShippedStagesTest, ::testing::ValuesIn(testing::ShippedTaskNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// A stage file written for a test.
std::filesystem::path WriteStages(const std::string& name, const core::Json& stages) {
  const auto dir = std::filesystem::temp_directory_path() / "axisbench_stages_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / (name + ".json");
  std::ofstream(file) << core::Json{{"stages", stages}}.dump(2);
  return file;
}

core::Json StageJson(const std::string& name, const core::Json& predicate) {
  return {{"name", name}, {"predicate", predicate}};
}

// A stage whose condition holds at reset is recorded as such and not credited; once it has
// been false and holds again it is. The stage after it is not blocked by it.
TEST(StageTrackerTest, AStageHeldAtResetIsNotCredited) {
  const TaskSpec task = Shipped("pick_up_bowl_lift");
  const StageList list = ReadStages(
      WriteStages("held_at_reset",
                  {StageJson("released", {{"type", "released"}, {"object", "bowl"}}),
                   StageJson("anywhere", {{"type", "tcp_near"}, {"object", "bowl"}, {"radius", 1.0}}),
                   StageJson("lifted", "success")}),
      task);
  {
    sim::World w = DefaultWorld(task);
    StagedRun run{StageTracker(task, list), SuccessTracker(task)};
    RunStaged(task, w, run, 20, [](int) { return sim::Action::Zero().eval(); });
    for (const auto& o : run.stages.outcomes()) EXPECT_EQ(o.first_step, -1);
    EXPECT_TRUE(run.stages.outcomes()[0].at_reset);
    EXPECT_TRUE(run.stages.outcomes()[0].at_end);
    EXPECT_TRUE(run.stages.outcomes()[1].at_reset);
    EXPECT_FALSE(run.stages.outcomes()[2].at_reset);
  }
  // The expert grasps (released turns false), lifts, then lets go: released is credited at the
  // first step after the opening; `anywhere` never turned false, so it stays uncredited; the
  // success stage is the task's own.
  sim::World w = DefaultWorld(task);
  Expert expert(task, kSeed);
  StagedRun run{StageTracker(task, list), SuccessTracker(task)};
  int success_at = -1;
  RunStaged(task, w, run, 110, [&](int t) {
    if (success_at < 0 && run.success.success()) success_at = t;
    return success_at < 0 ? expert.Act(w) : OpenGripper();
  });
  ASSERT_GE(success_at, 0) << "the expert lifted the bowl";
  const auto& o = run.stages.outcomes();
  EXPECT_GE(o[0].first_step, success_at) << "released only when the gripper opened";
  EXPECT_EQ(o[1].first_step, -1);
  EXPECT_EQ(o[2].first_step, run.success.success_step());
  EXPECT_EQ(run.stages.furthest(), 2);
}

// The expert reaches and grasps the bowl, lifts it, then opens the gripper away from the plate:
// reach, grasp and lift are recorded, over_plate and placed are not.
TEST(StageTrackerTest, AGraspLetGoIsReachAndGraspNotPlaced) {
  const TaskSpec task = Shipped("pick_place_bowl");
  const StageList list = LoadStages(task);
  sim::World w = DefaultWorld(task);
  Expert expert(task, kSeed);
  StagedRun run{StageTracker(task, list), SuccessTracker(task)};
  bool opened = false;
  constexpr int kLift = 2;  // index of the lift stage
  ASSERT_EQ(list.stages[kLift].name, "lift");
  RunStaged(task, w, run, 120, [&](int) {
    opened = opened || run.stages.outcomes()[kLift].first_step >= 0;
    return opened ? OpenGripper() : expert.Act(w);
  });
  const auto& o = run.stages.outcomes();
  EXPECT_GE(o[0].first_step, 0) << "reach";
  EXPECT_GT(o[1].first_step, o[0].first_step) << "grasp after reach";
  EXPECT_GE(o[2].first_step, o[1].first_step) << "lift";
  EXPECT_EQ(o[3].first_step, -1) << "over_plate";
  EXPECT_EQ(o[4].first_step, -1) << "placed";
  EXPECT_FALSE(o[1].at_end) << "let go";
  EXPECT_EQ(run.stages.furthest(), kLift);
  EXPECT_EQ(run.stages.ToJson()["furthest_stage"], "lift");
}

// Reading a bad stage file throws one InputError naming the file and the stage.
void ExpectBadStages(const std::string& name, const core::Json& stages, const std::string& task,
                     const std::vector<std::string>& needles) {
  const auto file = WriteStages(name, stages);
  try {
    ReadStages(file, Shipped(task));
    ADD_FAILURE() << name << ": no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    for (const auto& n : needles) EXPECT_NE(what.find(n), std::string::npos) << name << ": " << what;
  }
}

TEST(ReadStagesTest, BadFilesNameTheFileAndTheStage) {
  const core::Json reach = StageJson("reach", {{"type", "tcp_near"}, {"object", "bowl"}, {"radius", 0.08}});
  ExpectBadStages("empty", core::Json::array(), "pick_up_bowl", {"empty"});
  ExpectBadStages("unknown_type", {StageJson("reach", {{"type", "near"}, {"object", "bowl"}}), StageJson("done", "success")},
                  "pick_up_bowl", {"\"reach\"", "unknown success type \"near\""});
  ExpectBadStages("unknown_object", {StageJson("reach", {{"type", "tcp_near"}, {"object", "cup"}, {"radius", 0.1}}), StageJson("done", "success")},
                  "pick_up_bowl", {"\"reach\"", "cup"});
  ExpectBadStages("unknown_joint", {StageJson("pulled", {{"type", "joint"}, {"articulated", "cabinet"}, {"joint", "lid_joint"}, {"min_position", 0.03}}), StageJson("open", "success")},
                  "open_drawer", {"\"pulled\"", "lid_joint"});
  ExpectBadStages("unknown_link", {StageJson("reach", {{"type", "tcp_near"}, {"articulated", "cabinet"}, {"link", "knob"}, {"radius", 0.05}}), StageJson("open", "success")},
                  "open_drawer", {"\"reach\"", "no link 'knob'"});
  ExpectBadStages("unknown_articulated", {StageJson("grasp", {{"type", "grasped"}, {"articulated", "fridge"}}), StageJson("open", "success")},
                  "open_drawer", {"\"grasp\"", "fridge"});
  ExpectBadStages("last_not_success", core::Json::array({reach}), "pick_up_bowl", {"\"reach\"", "last stage must be the task's success"});
  ExpectBadStages("success_not_last", {StageJson("done", "success"), reach}, "pick_up_bowl", {"\"done\"", "must be the last"});
  ExpectBadStages("hold_steps", {StageJson("reach", {{"type", "tcp_near"}, {"object", "bowl"}, {"radius", 0.08}, {"hold_steps", 3}}), StageJson("done", "success")},
                  "pick_up_bowl", {"\"reach\"", "hold_steps"});
  ExpectBadStages("twice", {reach, reach, StageJson("done", "success")}, "pick_up_bowl", {"'reach' twice"});
  ExpectBadStages("both_targets", {StageJson("reach", {{"type", "tcp_near"}, {"object", "bowl"}, {"articulated", "cabinet"}, {"radius", 0.1}}), StageJson("done", "success")},
                  "pick_up_bowl", {"\"reach\"", "exactly one"});
}

TEST(ReadStagesTest, ATaskWithoutAStageFileHasItsSuccessAlone) {
  TaskSpec task = Shipped("pick_up_bowl");
  task.source = std::filesystem::temp_directory_path() / "no_such_dir" / "pick_up_bowl.json";
  const StageList list = LoadStages(task);
  ASSERT_EQ(list.stages.size(), 1u);
  EXPECT_TRUE(list.stages[0].is_success);
  EXPECT_EQ(list.stages[0].name, "success");
}

}  // namespace
}  // namespace axisbench::task
