#include "axisbench/eval/episode.hpp"

#include <gtest/gtest.h>

#include "axisbench/core/resources.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/policy/remote_policy.hpp"
#include "axisbench/task/placement.hpp"

namespace axisbench::eval {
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

}  // namespace
}  // namespace axisbench::eval
