// Sweeps: a `cues` list reaches the observation config, its JSON and the error messages; the
// grid may move an articulated object (the stove, the cabinet) as it moves a rigid one; a sweep
// without a grid draws whole placements from the task's training spawn regions.
#include "axisbench/rollout/sweep.hpp"

#include <gtest/gtest.h>

#include <set>

#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/cue/reticle.hpp"
#include "common/errors.hpp"

namespace axisbench::rollout {
namespace {

TEST(SweepTest, CuesListSetsTheObservationsCuesAndRoundTrips) {
  const core::Json j = core::Json::parse(R"({"grid": {"object": "bowl"},
      "cues": ["plucker", {"name": "r2", "type": "reticle", "crosshair_px": 3}]})");
  const SweepSpec s = ParseSweep(j, "s.json");
  ASSERT_TRUE(s.observation.cue_list.has_value());
  ASSERT_EQ(s.observation.cue_list->size(), 2u);
  EXPECT_EQ((*s.observation.cue_list)[1].config_as<cue::ReticleCueConfig>().crosshair_px, 3.0);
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
  sweep.grid->object = "stove";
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

// Whether xy lies in one of the spawn's regions (their full extent, to rounding).
bool InRegions(const task::Spawn& spawn, const Eigen::Vector2d& xy) {
  for (const auto& r : spawn.regions) {
    if (((xy - r.center).cwiseAbs().array() <= r.extent.array() / 2 + 1e-9).all()) return true;
  }
  return false;
}

constexpr int kTrainingEpisodes = 40;
constexpr uint64_t kSweepSeed = 0;  // the seed `demo` uses by default

TEST(SweepTest, WithoutAGridEveryEpisodeDrawsTheTrainingDistribution) {
  const SweepSpec sweep = ParseSweep(
      core::Json::parse(R"({"name": "train", "repeats": 20, "azimuth_offsets_deg": [0, 10]})"),
      "train.json");
  EXPECT_FALSE(sweep.grid.has_value());
  ASSERT_EQ(EpisodeCount(sweep), kTrainingEpisodes);
  // The JSON has no grid either, so a run's config.json parses back to the same sweep.
  const core::Json j = SweepToJson(sweep);
  EXPECT_FALSE(j.contains("grid"));
  EXPECT_FALSE(ParseSweep(j, "round trip").grid.has_value());

  for (const char* name : {"tasks/pick_place_bowl.json", "tasks/stove_moka.json"}) {
    const task::TaskSpec task = task::LoadTask(core::ResolveResource(name));
    std::set<int> regions;  // of the first object, over the sweep
    std::set<std::pair<double, double>> positions;
    for (int i = 0; i < EpisodeCount(sweep); ++i) {
      const EpisodeSpec e = EnumerateEpisode(task, sweep, i);
      const task::InitialPlacement p = EpisodePlacement(task, sweep, e);
      ASSERT_EQ(p.objects.size(), task.objects.size());
      ASSERT_EQ(p.articulated.size(), task.articulated.size());
      EXPECT_TRUE(e.in_distribution) << name << " " << i;
      EXPECT_EQ(e.ix, 0);
      EXPECT_EQ(e.iy, 0);
      EXPECT_EQ(e.azimuth, i / 20);
      // Every thing inside one of its own training regions, xy the first object's.
      for (size_t k = 0; k < p.objects.size(); ++k) {
        EXPECT_TRUE(InRegions(task.objects[k].spawn, p.objects[k].xy)) << name << " " << i;
        EXPECT_GE(p.objects[k].region, 0);
      }
      for (size_t k = 0; k < p.articulated.size(); ++k) {
        EXPECT_TRUE(InRegions(task.articulated[k].spawn, p.articulated[k].xy)) << name << " " << i;
      }
      EXPECT_NEAR((e.xy - p.objects[0].xy).norm(), 0.0, kPositionTolerance) << name << " " << i;
      // Deterministic: the same index gives the same placement.
      const task::InitialPlacement again = EpisodePlacement(task, sweep, EnumerateEpisode(task, sweep, i));
      EXPECT_EQ(again.objects[0].xy, p.objects[0].xy);
      EXPECT_EQ(again.objects[0].yaw, p.objects[0].yaw);
      regions.insert(p.objects[0].region);
      positions.insert({p.objects[0].xy.x(), p.objects[0].xy.y()});
      // Not the placement `demo --seed 0` recorded as its episode i (the training data).
      core::Rng demo_rng = core::Rng::ForEpisode(kSweepSeed, static_cast<uint64_t>(i));
      const task::InitialPlacement demo = task::SampleInitialPlacement(task, demo_rng);
      EXPECT_GT((demo.objects[0].xy - p.objects[0].xy).norm(), kPositionTolerance) << name << " " << i;
    }
    // The draws spread over the regions and never repeat a position.
    EXPECT_EQ(regions.size(), task.objects[0].spawn.regions.size()) << name;
    EXPECT_EQ(positions.size(), static_cast<size_t>(kTrainingEpisodes)) << name;
  }
}

}  // namespace
}  // namespace axisbench::rollout
