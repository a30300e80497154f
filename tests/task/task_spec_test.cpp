#include "axisbench/task/task_spec.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/task/predicates.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using core::Json;
using testing::Shipped;
using testing::TasksDir;

TEST(TaskSpecTest, EveryShippedTaskLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(TasksDir())) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const TaskSpec t = LoadTask(entry.path());
    EXPECT_EQ(t.name, entry.path().stem().string());
    EXPECT_FALSE(t.instruction.empty());
    ++count;
  }
  EXPECT_GE(count, static_cast<int>(testing::ShippedTaskNames().size()));
  for (const auto& name : testing::ShippedTaskNames()) {
    EXPECT_TRUE(std::filesystem::exists(TasksDir() / (name + ".json"))) << name;
  }
}

TEST(TaskSpecTest, ShippedTasksReadAsDocumented) {
  const TaskSpec bowl = Shipped("pick_up_bowl");
  ASSERT_EQ(bowl.objects.size(), 1u);
  EXPECT_EQ(bowl.objects[0].spec.shape, sim::ObjectShape::kBowl);
  EXPECT_EQ(bowl.objects[0].spawn.regions.size(), 8u);  // eight clusters, LIBERO-Spatial style
  EXPECT_EQ(bowl.success.type, "contact");
  // The bowl is grasped across: its outer diameter must fit the RG2's 110 mm stroke.
  constexpr double kMaxGraspWidth = 0.100;  // m, leaves 5 mm per finger
  EXPECT_LT(2 * bowl.objects[0].spec.size.x(), kMaxGraspWidth);
  EXPECT_EQ(Shipped("pick_up_bowl_lift").success.type, "lift");
  EXPECT_DOUBLE_EQ(Shipped("pick_up_bowl_lift").success.Params<LiftParams>().height, 0.05);
  EXPECT_DOUBLE_EQ(Shipped("pick_up_pear").success.Params<LiftParams>().height, 0.10);
  EXPECT_EQ(Shipped("pick_place_grape").success.Params<PlaceParams>().target, "plate");
  const TaskSpec drawer = Shipped("open_drawer");
  ASSERT_EQ(drawer.articulated.size(), 1u);
  EXPECT_EQ(drawer.success.type, "joint");
  EXPECT_DOUBLE_EQ(drawer.success.Params<JointParams>().min_position, 0.10);
}

TEST(TaskSpecTest, JsonRoundTripKeepsEveryField) {
  for (const auto& name : testing::ShippedTaskNames()) {
    SCOPED_TRACE(name);
    const TaskSpec t = Shipped(name);
    const Json j = TaskToJson(t);
    const TaskSpec back = ParseTask(j, "round trip");
    EXPECT_EQ(TaskToJson(back), j);
  }
}

TEST(TaskSpecTest, DefaultsFillWhatIsLeftOut) {
  const Json minimal = Json::parse(R"({
    "name": "tiny", "instruction": "touch the cube",
    "objects": [{"name": "cube", "shape": "box", "size": [0.04, 0.04, 0.04],
                 "spawn": {"default": {"xy": [0.5, 0.1]}}}],
    "success": {"type": "contact", "object": "cube"}})");
  const TaskSpec t = ParseTask(minimal, "tiny.json");
  const TaskSpec defaults;
  EXPECT_EQ(t.max_steps, defaults.max_steps);
  EXPECT_DOUBLE_EQ(t.physics.control_hz, 10.0);
  EXPECT_DOUBLE_EQ(t.expert.max_step, defaults.expert.max_step);
  EXPECT_EQ(t.cameras.wrist.link, "wrist_camera");
  ASSERT_TRUE(t.objects[0].spawn.default_xy.has_value());
  EXPECT_TRUE(t.objects[0].spawn.regions.empty());
  EXPECT_DOUBLE_EQ(t.objects[0].spec.mass, sim::ObjectSpec().mass);
}

// One kind of bad task file: how to spoil a valid task, and what the error must say.
struct BadTask {
  std::string name;
  std::string base;  // shipped task to start from
  std::function<void(Json&)> spoil;
  std::string expected;  // substring of the message after "<file>: "
};

void PrintTo(const BadTask& bad, std::ostream* os) { *os << bad.name; }

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    LoadTask(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

class BadTaskTest : public ::testing::TestWithParam<BadTask> {};

TEST_P(BadTaskTest, ErrorNamesFileAndKeyPath) {
  const BadTask& bad = GetParam();
  Json j = core::ReadJsonFile(TasksDir() / (bad.base + ".json"));
  bad.spoil(j);
  const auto dir =
      std::filesystem::temp_directory_path() / ("axisbench_task_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / (bad.name + ".json");
  std::ofstream(path) << j.dump(2);
  const std::string message = ErrorOf(path);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(bad.expected), std::string::npos) << message;
}

std::vector<BadTask> BadTasks() {
  return {
      {"unknown_top_level_key", "pick_up_bowl", [](Json& j) { j["colour"] = "red"; },
       "colour: unknown key"},
      {"unknown_nested_key", "pick_up_bowl",
       [](Json& j) {
         j["objects"][0]["spawn"]["regions"][1]["centre"] = {0.5, 0.1};
       },
       "objects[0].spawn.regions[1].centre: unknown key"},
      {"wrong_type", "pick_up_bowl", [](Json& j) { j["objects"][0]["mass"] = "heavy"; },
       "objects[0].mass: expected a number, got \"heavy\""},
      {"wrong_array_length", "pick_up_bowl",
       [](Json& j) {
         j["objects"][0]["size"] = {0.04, 0.006};
       },
       "objects[0].size: expected an array of 3 numbers"},
      {"out_of_range", "pick_up_bowl", [](Json& j) { j["objects"][0]["friction"] = -0.5; },
       "objects[0].friction: value -0.5 out of range"},
      {"non_positive_size", "pick_up_pear", [](Json& j) { j["objects"][0]["size"][0] = 0.0; },
       "objects[0].size[0]: must be positive for a sphere"},
      {"unknown_object_reference", "pick_place_bowl",
       [](Json& j) { j["success"]["target"] = "tray"; }, "success.target: no object named 'tray'"},
      {"empty_regions", "pick_up_bowl",
       [](Json& j) { j["objects"][0]["spawn"]["regions"] = Json::array(); },
       "objects[0].spawn.regions: no regions"},
      {"region_off_the_table", "pick_up_bowl",
       [](Json& j) {
         j["objects"][0]["spawn"]["regions"][2]["center"] = {0.5, 0.9};
       },
       "objects[0].spawn.regions[2].center: region leaves the table top"},
      {"no_spawn_at_all", "pick_up_bowl",
       [](Json& j) { j["objects"][0]["spawn"] = Json::object(); },
       "objects[0].spawn: give `regions`, `default` or both"},
      {"missing_required_key", "pick_up_bowl", [](Json& j) { j["success"].erase("type"); },
       "success.type: required key is missing"},
      {"unknown_shape", "pick_up_bowl", [](Json& j) { j["objects"][0]["shape"] = "cone"; },
       "objects[0].shape: unknown shape \"cone\""},
      {"unknown_success_type", "pick_up_bowl", [](Json& j) { j["success"]["type"] = "stack"; },
       "success.type: unknown success type"},
      {"duplicate_name", "pick_place_bowl", [](Json& j) { j["objects"][1]["name"] = "bowl"; },
       "objects[1].name: duplicate name 'bowl'"},
      {"non_integer_steps", "pick_up_bowl", [](Json& j) { j["control"]["max_steps"] = 10.5; },
       "control.max_steps: expected an integer"},
      {"rates_not_a_multiple", "pick_up_bowl", [](Json& j) { j["control"]["physics_hz"] = 333.0; },
       "control.physics_hz: physics_hz / control_hz must be a positive integer"},
      {"unknown_joint", "open_drawer", [](Json& j) { j["success"]["joint"] = "lid_joint"; },
       "success.joint: no movable joint 'lid_joint'"},
      {"missing_urdf", "open_drawer",
       [](Json& j) { j["articulated"][0]["urdf"] = "tasks/assets/nope.urdf"; },
       "articulated[0].urdf: "},
      {"inverted_yaw_range", "pick_up_bowl",
       [](Json& j) {
         j["objects"][0]["spawn"]["regions"][0]["yaw_deg"] = {30, -30};
       },
       "objects[0].spawn.regions[0].yaw_deg: min 30 exceeds max -30"},
      {"cover_unknown_key", "close_pot", [](Json& j) { j["success"]["min_area"] = 0.5; },
       "success.min_area: unknown key (allowed: type, contact_distance, object, target, "
       "min_fraction, max_tilt_deg, max_gap, max_speed, hold_steps)"},
      {"cover_fraction_out_of_range", "close_pot",
       [](Json& j) { j["success"]["min_fraction"] = 1.5; },
       "success.min_fraction: value 1.5 out of range"},
      {"cover_target_is_the_object", "close_pot", [](Json& j) { j["success"]["target"] = "lid"; },
       "success.target: the target must differ from the object"},
      {"inside_target_not_a_container", "put_both",
       [](Json& j) { j["success"]["all"][0]["target"] = "butter"; },
       "success.all[0].target: 'butter' is a box, not a container"},
      {"all_member_hold_steps", "put_both",
       [](Json& j) { j["success"]["all"][1]["hold_steps"] = 2; },
       "success.all[1].hold_steps: a member of `all` takes no hold_steps"},
      {"all_empty", "put_both", [](Json& j) { j["success"]["all"] = Json::array(); },
       "success.all: expected a non-empty array of predicates"},
      {"all_member_unknown_object", "put_both",
       [](Json& j) { j["success"]["all"][1]["object"] = "milk"; },
       "success.all[1].object: no object named 'milk'"},
      {"upright_tilt_out_of_range", "close_pot",
       [](Json& j) {
         j["success"] = {{"type", "upright"}, {"object", "pot"}, {"max_tilt_deg", 120}};
       },
       "success.max_tilt_deg: value 120 out of range"},
      {"joint_released_not_bool", "turn_on_stove",
       [](Json& j) { j["success"]["released"] = "yes"; },
       "success.released: expected true or false"},
      {"fov_and_fx_both_given", "pick_up_bowl",
       [](Json& j) { j["cameras"]["front"]["fx"] = 200.0; },
       "cameras.front.fx: give either fov_deg or fx, fy, cx, cy"},
  };
}

INSTANTIATE_TEST_SUITE_P(Kinds, BadTaskTest, ::testing::ValuesIn(BadTasks()),
                         [](const ::testing::TestParamInfo<BadTask>& p) { return p.param.name; });

TEST(TaskSpecTest, MalformedJsonNamesTheFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("axisbench_task_malformed_" + std::to_string(getpid()) + ".json");
  std::ofstream(path) << "{\"name\": \"x\",";
  const std::string message = ErrorOf(path);
  std::filesystem::remove(path);
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("invalid JSON"), std::string::npos) << message;
}

TEST(TaskSpecTest, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadTask("tasks/no_such_task.json"), InputError);
}

}  // namespace
}  // namespace axisbench::task
