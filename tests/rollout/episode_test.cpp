#include "axisbench/rollout/episode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "axisbench/core/resources.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/policy/remote_policy.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::rollout {
namespace {

class EpisodeTest : public ::testing::Test {
 protected:
  EpisodeTest()
      : task_(task::LoadTask(core::ResolveResource("tasks/pick_up_bowl.json"))),
        world_(task::MakeWorldSpec(task_),
               task::SimPlacement(task_, task::DefaultPlacement(task_))),
        observer_(task_, world_.model().VisualModel()) {}

  policy::LocalPolicyServer Server(std::vector<std::string> args) {
    policy::LocalServerOptions o;
    o.args = std::move(args);
    return policy::LocalPolicyServer(o);
  }
  static policy::ClientOptions Fast() {
    policy::ClientOptions c;
    c.connect_timeout_s = 10;
    c.request_timeout_s = 2;
    return c;
  }

  task::TaskSpec task_;
  sim::World world_;
  Observer observer_;
};

TEST_F(EpisodeTest, ExpertPolicySucceedsAndEveryStepIsRecorded) {
  ExpertPolicy expert(task_, world_, 1);
  int recorded = 0;
  EpisodeOptions options;
  options.render = false;
  const EpisodeStats s = RunEpisode(world_, observer_, expert, task_, options,
                                    [&](const sim::World&, const Frame&, const sim::Action&) {
                                      ++recorded;
                                    });
  EXPECT_TRUE(s.error.empty()) << s.error;
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.steps, s.success_step);  // stopped at success
  EXPECT_EQ(recorded, s.steps);
  EXPECT_EQ(s.queries, s.steps);
  EXPECT_LT(s.steps, task_.max_steps);
}

TEST_F(EpisodeTest, ExpertActionsAreTheExpertsRoundedToFloat32) {
  // The expert policy answers the scripted expert's action rounded to nearest float32, every
  // element, so a replay of the stored float32 actions executes what the demonstration
  // executed. GCC 12 at -O3 vectorized the rounding loop and left element 4 (a rotation)
  // unrounded (CMakeLists.txt): this failed then. A twin expert of the same seed reads the same
  // world, so it gives the unrounded actions.
  ExpertPolicy policy(task_, world_, 1);
  task::Expert twin(task_, 1);
  int rounded = 0;  // elements the rounding changed
  for (int t = 0; t < 40; ++t) {
    const sim::Action raw = twin.Act(world_);
    const policy::ActionChunk chunk = policy.Act({});
    ASSERT_EQ(chunk.actions.size(), 1u);
    for (int k = 0; k < policy::kActionDim; ++k) {
      const double want = static_cast<float>(raw[k]);
      EXPECT_EQ(chunk.actions[0][k], want) << "step " << t << " element " << k;
      rounded += want != raw[k];
    }
    world_.Step(Eigen::Map<const sim::Action>(chunk.actions[0].data()));
  }
  EXPECT_GT(rounded, 40);  // the check has work to do: most elements are not float32 values
}

TEST_F(EpisodeTest, ZeroServerNeverSucceedsAndRunsToTheLimit) {
  auto server = Server({"--policy", "zero", "--chunk", "5"});
  policy::RemotePolicy remote(server.url(), Fast());
  EpisodeOptions options;
  options.max_steps = 12;
  options.replan_steps = 4;
  const EpisodeStats s = RunEpisode(world_, observer_, remote, task_, options);
  EXPECT_TRUE(s.error.empty()) << s.error;
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.steps, 12);
  EXPECT_EQ(s.queries, 3);  // 4 of each 5-action chunk executed
  EXPECT_EQ(s.latency_ms.size(), 3u);
}

TEST_F(EpisodeTest, PolicyFaultsBecomeTheEpisodesError) {
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"--policy", "zero", "--fault", "nan", "--fault-after", "2"}, "NaN in actions"},
      {{"--policy", "zero", "--fault", "bad-shape"}, "actions"},
      {{"--policy", "zero", "--fault", "text-error"}, "Traceback"},
      {{"--policy", "zero", "--fault", "hang"}, "no reply within"},
  };
  for (const auto& c : cases) {
    auto server = Server(c.args);
    policy::RemotePolicy remote(server.url(), Fast());
    world_.Reset();
    const EpisodeStats s = RunEpisode(world_, observer_, remote, task_);
    EXPECT_NE(s.error.find(c.expected), std::string::npos) << c.args[3] << ": " << s.error;
    EXPECT_FALSE(s.success);
    EXPECT_LT(s.steps, task_.max_steps);
  }
}

TEST_F(EpisodeTest, InterleavedEpisodesEndAsEachDoesAlone) {
  // A worker holding several episodes advances them in turn, each with its own world and
  // observer (sharing one renderer): every episode's record must be what it is run alone, bit
  // for bit. Scripted experts on three sampled placements, rendering on, one step of each in
  // turn.
  constexpr int kEpisodes = 3;
  const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task_));
  const auto make_world = [&](int i) {
    core::Rng rng = core::Rng::ForEpisode(7, static_cast<uint64_t>(i));
    return std::make_unique<sim::World>(
        model, task::SimPlacement(task_, task::SampleInitialPlacement(task_, rng)));
  };
  EpisodeOptions options;
  options.build_observation = false;
  std::vector<EpisodeStats> alone;
  for (int i = 0; i < kEpisodes; ++i) {
    const auto world = make_world(i);
    observer_.SetEpisode(10.0 * i, {}, static_cast<uint64_t>(i));
    ExpertPolicy expert(task_, *world, static_cast<uint64_t>(i));
    alone.push_back(RunEpisode(*world, observer_, expert, task_, options));
  }
  std::vector<std::unique_ptr<sim::World>> worlds;
  std::vector<std::unique_ptr<Observer>> observers;
  std::vector<std::unique_ptr<ExpertPolicy>> experts;
  std::vector<Episode> episodes;
  for (int i = 0; i < kEpisodes; ++i) {
    worlds.push_back(make_world(i));
    observers.push_back(observer_.Sibling());
    observers.back()->SetEpisode(10.0 * i, {}, static_cast<uint64_t>(i));
    experts.push_back(std::make_unique<ExpertPolicy>(task_, *worlds.back(), static_cast<uint64_t>(i)));
    episodes.emplace_back(*worlds.back(), *observers.back(), task_, options);
  }
  for (bool running = true; running;) {
    running = false;
    for (int i = 0; i < kEpisodes; ++i) {
      Episode& e = episodes[i];
      e.Advance();
      if (e.ended()) continue;
      running = true;
      ASSERT_EQ(e.phase(), Episode::Phase::kNeedsQuery);
      e.Deliver(experts[i]->Act(e.TakeObservation()), 0.0);
    }
  }
  for (int i = 0; i < kEpisodes; ++i) {
    const EpisodeStats& s = episodes[i].stats();
    EXPECT_TRUE(alone[i].success) << i;
    EXPECT_EQ(s.success, alone[i].success) << i;
    EXPECT_EQ(s.steps, alone[i].steps) << i;
    EXPECT_EQ(s.success_step, alone[i].success_step) << i;
    EXPECT_EQ(s.queries, alone[i].queries) << i;
    EXPECT_EQ(s.actions_hash, alone[i].actions_hash) << i;
  }
  // Different placements, different actions: the hash tells episodes apart.
  EXPECT_NE(alone[0].actions_hash, alone[1].actions_hash);
}

TEST_F(EpisodeTest, AnEpisodeEndsWithTheErrorOfAFailedOrNonFiniteAnswer) {
  EpisodeOptions options;
  options.render = false;
  Episode failed(world_, observer_, task_, options);
  failed.Advance();
  ASSERT_EQ(failed.phase(), Episode::Phase::kNeedsQuery);
  failed.Fail("policy server at ws://x: no reply within 2 s");
  EXPECT_TRUE(failed.ended());
  EXPECT_EQ(failed.stats().error, "policy server at ws://x: no reply within 2 s");
  EXPECT_EQ(failed.stats().queries, 0);

  Episode nan(world_, observer_, task_, options);
  nan.Advance();
  policy::ActionChunk chunk;
  chunk.actions.push_back({0, 0, std::nan(""), 0, 0, 0, 0});
  nan.Deliver(chunk, 1.0);
  EXPECT_TRUE(nan.ended());
  EXPECT_EQ(nan.stats().error, "policy reply: NaN in actions[0][2]");
  EXPECT_EQ(nan.stats().steps, 0);
}

}  // namespace
}  // namespace axisbench::rollout
