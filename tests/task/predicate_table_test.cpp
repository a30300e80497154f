// The predicate table: a predicate registered in one place (this test, nowhere else) is read
// from a task's JSON, written back, checked, and evaluated by the success tracker on a real
// World (real Bullet) in states the test sets.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/predicate.hpp"
#include "axisbench/task/success.hpp"
#include "axisbench/task/task_spec.hpp"
#include "common/errors.hpp"

namespace axisbench::task {
namespace {

using axisbench::testing::MessageOf;
using core::Json;

constexpr double kPastThreshold = 0.01;  // m, how far above or below min_z the test goes

// The test-only predicate: `object`'s centre of mass at least min_z above the world origin.
struct AboveZParams {
  std::string object;
  double min_z = 0.1;  // m, world z
};

const core::FieldList<AboveZParams>& AboveZFields() {
  static const core::FieldList<AboveZParams> list =
      core::FieldList<AboveZParams>()
          .String("object", &AboveZParams::object, core::kAnyString, "an object of the task")
          .Required()
          .Number("min_z", &AboveZParams::min_z, core::Range::Closed(0.0, 2.0), "m, world z");
  return list;
}

PredicateType AboveZ() {
  return PredicateRow<AboveZParams>(
      "object_above_z", "`object`'s COM at least min_z high", AboveZFields(),
      [](const SuccessSpec& s, const sim::World& w) {
        const AboveZParams& p = s.Params<AboveZParams>();
        return w.ObjectPose(w.ObjectIndex(p.object)).translation().z() >= p.min_z;
      },
      [](const SuccessSpec& s, const TaskSpec& task, const core::FieldScope& scope) {
        const std::string& name = s.Params<AboveZParams>().object;
        if (task.ObjectIndex(name) < 0) scope.Fail("object", "no object named '" + name + "'");
      },
      [](const SuccessSpec& s, const TaskSpec&) {
        ExpertRole r;
        r.plan = ExpertPlan::kGraspAndHold;
        r.object = s.Params<AboveZParams>().object;
        return r;
      });
}

Json Task(const Json& success) {
  Json j = Json::parse(R"({
    "name": "tiny", "instruction": "raise the cube",
    "objects": [{"name": "cube", "shape": "box", "size": [0.04, 0.04, 0.04],
                 "spawn": {"default": {"xy": [0.5, 0.1]}}}]})");
  j["success"] = success;
  return j;
}

Json AboveZJson() {
  return Json::parse(R"({"type": "object_above_z", "object": "cube", "min_z": 0.2,
                         "hold_steps": 2})");
}

std::string ParseError(const Json& success) {
  return MessageOf([&] { ParseTask(Task(success), "tiny.json"); });
}

class PredicateTableTest : public ::testing::Test {
 protected:
  void SetUp() override { RegisterPredicate(AboveZ()); }
  void TearDown() override { UnregisterPredicate("object_above_z"); }
};

TEST_F(PredicateTableTest, ARegisteredPredicateIsReadAndWrittenBack) {
  const TaskSpec t = ParseTask(Task(AboveZJson()), "tiny.json");
  EXPECT_EQ(t.success.type, "object_above_z");
  EXPECT_EQ(t.success.hold_steps, 2);
  EXPECT_EQ(t.success.Params<AboveZParams>().object, "cube");
  EXPECT_DOUBLE_EQ(t.success.Params<AboveZParams>().min_z, 0.2);
  const Json written = TaskToJson(t);
  EXPECT_EQ(written.at("success"), Json::parse(R"({"type": "object_above_z", "object": "cube",
      "min_z": 0.2, "hold_steps": 2, "contact_distance": 0.001})"));
  EXPECT_EQ(TaskToJson(ParseTask(written, "written")), written);
  // Left out, min_z is its struct's initialiser.
  Json j = AboveZJson();
  j.erase("min_z");
  EXPECT_DOUBLE_EQ(ParseTask(Task(j), "tiny.json").success.Params<AboveZParams>().min_z, 0.1);
  // As a member of `all`, beside a built-in.
  const Json all = {{"type", "all"},
                    {"all", Json::array({{{"type", "object_above_z"}, {"object", "cube"}},
                                         {{"type", "contact"}, {"object", "cube"}}})}};
  const TaskSpec both = ParseTask(Task(all), "tiny.json");
  ASSERT_EQ(ExpertStages(both.success).size(), 2u);
  EXPECT_EQ(ExpertStages(both.success)[0]->type, "object_above_z");
  EXPECT_EQ(ExpertRoleOf(*ExpertStages(both.success)[0], both).object, "cube");
}

TEST_F(PredicateTableTest, ErrorsNameTheKeyPathInTheLoadersWords) {
  Json j = AboveZJson();
  j["height"] = 0.3;
  EXPECT_EQ(ParseError(j),
            "tiny.json: success.height: unknown key (allowed: type, contact_distance, object, "
            "min_z, hold_steps)");
  j = AboveZJson();
  j["min_z"] = 5;
  EXPECT_EQ(ParseError(j), "tiny.json: success.min_z: value 5 out of range [0, 2]");
  j = AboveZJson();
  j["object"] = "ball";
  EXPECT_EQ(ParseError(j), "tiny.json: success.object: no object named 'ball'");
  j = AboveZJson();
  j.erase("object");
  EXPECT_EQ(ParseError(j), "tiny.json: success.object: required key is missing");
  j["type"] = "object_below_z";
  EXPECT_EQ(ParseError(j),
            "tiny.json: success.type: unknown success type \"object_below_z\" (contact, lift, "
            "place, joint, upright, inside, cover, all, tcp_near, grasped, over, released, "
            "object_above_z)");
  // A task changed in code is checked by the same rows.
  TaskSpec t = ParseTask(Task(AboveZJson()), "tiny.json");
  t.source.clear();
  t.success.Params<AboveZParams>().min_z = -1;
  EXPECT_EQ(MessageOf([&] { ValidateTask(t); }),
            "task 'tiny': success.min_z: value -1 out of range [0, 2]");
  t.success.Params<AboveZParams>().min_z = 0.2;
  t.success.Params<AboveZParams>().object = "ball";
  EXPECT_EQ(MessageOf([&] { ValidateTask(t); }),
            "task 'tiny': success.object: no object named 'ball'");
}

TEST_F(PredicateTableTest, TheTrackerEvaluatesItOnARealWorld) {
  const TaskSpec t = ParseTask(Task(AboveZJson()), "tiny.json");
  sim::World w(MakeWorldSpec(t), SimPlacement(t, DefaultPlacement(t)));
  const double min_z = t.success.Params<AboveZParams>().min_z;
  ASSERT_LT(w.ObjectPose(0).translation().z(), min_z);  // resting on the table
  EXPECT_FALSE(Success(t, w));
  core::Pose X = w.ObjectPose(0);
  X.translation().z() = min_z + kPastThreshold;
  w.SetObjectPose(0, X);
  EXPECT_TRUE(Success(t, w));
  SuccessTracker tracker(t);
  EXPECT_FALSE(tracker.Update(w)) << "hold_steps 2: one step is not enough";
  EXPECT_TRUE(tracker.Update(w));
  X.translation().z() = min_z - kPastThreshold;
  w.SetObjectPose(0, X);
  EXPECT_FALSE(Success(t, w));
  EXPECT_TRUE(tracker.Update(w)) << "latched";
}

TEST_F(PredicateTableTest, RegistrationNamesAreUniqueAndUnregisteringRemovesTheRow) {
  EXPECT_THROW(RegisterPredicate(AboveZ()), InternalError);
  PredicateType incomplete;
  incomplete.name = "incomplete";
  EXPECT_THROW(RegisterPredicate(incomplete), InternalError);
  ASSERT_NE(FindPredicate("object_above_z"), nullptr);
  UnregisterPredicate("object_above_z");
  EXPECT_EQ(FindPredicate("object_above_z"), nullptr);
  EXPECT_EQ(ParseError(AboveZJson()).find("unknown success type \"object_above_z\""),
            std::string("tiny.json: success.type: ").size());
  UnregisterPredicate("contact");  // built-in rows stay
  EXPECT_NE(FindPredicate("contact"), nullptr);
  RegisterPredicate(AboveZ());  // for TearDown
}

TEST(BuiltinPredicateTest, EveryShippedTypeIsARowInOrder) {
  const std::vector<std::string> builtins = {"contact", "lift",     "place",   "joint",
                                             "upright", "inside",   "cover",   "all",
                                             "tcp_near", "grasped", "over",    "released"};
  const std::vector<std::string> names = PredicateNames();
  ASSERT_GE(names.size(), builtins.size());
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + builtins.size()), builtins);
}

}  // namespace
}  // namespace axisbench::task
