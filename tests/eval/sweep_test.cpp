// Sweeps: a `cues` list reaches the observation config, its JSON and the error messages; the
// grid may move an articulated object (the stove, the cabinet) as it moves a rigid one.
#include "axisbench/eval/sweep.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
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

constexpr double kPositionTolerance = 1e-12;  // m

TEST(SweepTest, GridMovesAnArticulatedObject) {
  const task::TaskSpec task = task::LoadTask(core::ResolveResource("tasks/turn_on_stove.json"));
  const SweepSpec sweep = LoadSweep(core::ResolveResource("tasks/sweeps/turn_on_stove_4x4.json"));
  ASSERT_EQ(EpisodeCount(sweep), 16);
  int inside = 0;
  for (int i = 0; i < EpisodeCount(sweep); ++i) {
    const EpisodeSpec e = EnumerateEpisode(task, sweep, i);
    const task::InitialPlacement p = EpisodePlacement(task, sweep, e);
    ASSERT_EQ(p.articulated.size(), 1u);
    EXPECT_NEAR((p.articulated[0].xy - e.xy).norm(), 0.0, kPositionTolerance) << i;
    bool in_region = false;
    for (const auto& r : task.articulated[0].spawn.regions) {
      in_region = in_region ||
                  ((e.xy - r.center).cwiseAbs().array() <= r.extent.array() / 2 + 1e-9).all();
    }
    EXPECT_EQ(e.in_distribution, in_region) << i;
    inside += e.in_distribution;
  }
  // The grid spans the four clusters and the gaps between them.
  EXPECT_GT(inside, 0);
  EXPECT_LT(inside, EpisodeCount(sweep));
}

TEST(SweepTest, GridObjectMustNameAnObjectOrArticulatedObject) {
  const task::TaskSpec task = task::LoadTask(core::ResolveResource("tasks/open_drawer.json"));
  SweepSpec sweep = LoadSweep(core::ResolveResource("tasks/sweeps/open_drawer_4x4.json"));
  EXPECT_NO_THROW(EnumerateEpisode(task, sweep, 0));
  sweep.grid.object = "stove";
  try {
    EnumerateEpisode(task, sweep, 0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid.object: the task has no object or articulated "
                                         "object 'stove'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace axisbench::eval
