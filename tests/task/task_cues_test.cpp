// A task's `cues` list: default, parsing, round trip and errors that name the key.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/plucker.hpp"
#include "axisbench/cue/trace.hpp"
#include "axisbench/task/task_spec.hpp"
#include "common/errors.hpp"

namespace axisbench::task {
namespace {

using core::Json;

Json Minimal() {
  return Json::parse(R"({
    "name": "tiny", "instruction": "touch the cube",
    "objects": [{"name": "cube", "shape": "box", "size": [0.04, 0.04, 0.04],
                 "spawn": {"default": {"xy": [0.5, 0.1]}}}],
    "success": {"type": "contact", "object": "cube"}})");
}

TEST(TaskCuesTest, DefaultIsAxisCueAndAListParsesAndRoundTrips) {
  const TaskSpec plain = ParseTask(Minimal(), "tiny.json");
  ASSERT_EQ(plain.cues.size(), 1u);
  EXPECT_EQ(plain.cues[0], *cue::BuiltinCue("axis_cue"));

  Json j = Minimal();
  j["cues"] = Json::parse(R"(["plucker", {"name": "short", "type": "trace", "length": 3}])");
  const TaskSpec t = ParseTask(j, "tiny.json");
  ASSERT_EQ(t.cues.size(), 2u);
  EXPECT_EQ(t.cues[0].type, &cue::PluckerCueType());
  EXPECT_EQ(t.cues[1].name, "short");
  EXPECT_EQ(t.cues[1].config_as<cue::TraceCueConfig>().length, 3);
  const Json back = TaskToJson(t);
  EXPECT_EQ(ParseTask(back, "round trip").cues, t.cues);
  EXPECT_EQ(back["cues"][1]["length"], 3);
}

TEST(TaskCuesTest, BadEntriesNameFileAndKey) {
  Json j = Minimal();
  j["cues"] = Json::parse(R"(["axis_cue", {"name": "r", "type": "reticle", "step_m": -1}])");
  const std::string message = testing::MessageOf([&] { ParseTask(j, "tiny.json"); });
  EXPECT_NE(message.find("tiny.json: cues[1].step_m"), std::string::npos) << message;
  j["cues"] = Json::parse(R"([{"name": "rgb", "type": "plucker"}])");
  EXPECT_NE(testing::MessageOf([&] { ParseTask(j, "tiny.json"); }).find("reserved"),
            std::string::npos);
}

}  // namespace
}  // namespace axisbench::task
