// A sweep's `cues` list reaches the observation config, its JSON and the error messages.
#include "axisbench/eval/sweep.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "common/errors.hpp"

namespace axisbench::eval {
namespace {

TEST(SweepTest, CuesListSetsTheObservationsCuesAndRoundTrips) {
  const core::Json j = core::Json::parse(R"({"grid": {"object": "bowl"},
      "cues": ["plucker", {"name": "r2", "type": "reticle", "crosshair_px": 3}]})");
  const SweepSpec s = ParseSweep(j, "s.json");
  ASSERT_TRUE(s.observation.cue_list.has_value());
  ASSERT_EQ(s.observation.cue_list->size(), 2u);
  EXPECT_EQ((*s.observation.cue_list)[1].reticle.crosshair_px, 3.0);
  const SweepSpec back = ParseSweep(SweepToJson(s), "round trip");
  EXPECT_EQ(back.observation.cue_list, s.observation.cue_list);
  // Without the key the task's list applies.
  EXPECT_FALSE(ParseSweep(core::Json::parse(R"({"grid": {"object": "bowl"}})"), "s.json")
                   .observation.cue_list.has_value());
  EXPECT_NE(testing::MessageOf([] {
              ParseSweep(core::Json::parse(R"({"grid": {"object": "bowl"}, "cues": ["laser"]})"),
                         "s.json");
            }).find("s.json: cues[0]"),
            std::string::npos);
}

}  // namespace
}  // namespace axisbench::eval
