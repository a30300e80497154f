// `axisbench eval` / `report` end to end: the real binary against the real Python server; the
// lock that keeps a run directory to one run at a time; and the worker's world, reset for each
// episode, against fresh worlds.
#include <gtest/gtest.h>

#include <cstdio>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <nlohmann/json.hpp>
#include <thread>

#include "axisbench/core/json.hpp"
#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/policy/local_server.hpp"
#include "axisbench/rollout/episode.hpp"
#include "axisbench/rollout/evaluate.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/rollout/sweep.hpp"
#include "axisbench/score/report.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/placement.hpp"
#include "common/errors.hpp"
#include "common/subprocess.hpp"

namespace axisbench::rollout {

using score::Wilson95;

namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::MessageOf;

constexpr double kMinOracleRate = 0.90;  // issue 5: an oracle sweep succeeds >= 90%

class EvaluateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("axb_eval_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static policy::LocalPolicyServer Server(std::vector<std::string> args) {
    policy::LocalServerOptions o;
    o.args = std::move(args);
    return policy::LocalPolicyServer(o);
  }

  testing::ProcessResult Eval(const std::string& url, const fs::path& out,
                              std::vector<std::string> extra = {},
                              const std::string& sweep = "tasks/sweeps/pick_up_bowl_4x4.json") {
    std::vector<std::string> argv = {AXISBENCH_BINARY, "eval", "--task",
                                     (core::ResourceRoot() / "tasks/pick_up_bowl.json").string(),
                                     "--sweep", (core::ResourceRoot() / sweep).string(),
                                     "--policy", url, "--out", out.string(), "--quiet",
                                     "--connect-timeout", "3", "--request-timeout", "2"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::RunProcess(argv);
  }

  // index -> (success, error) of a run's episodes.jsonl; fails on a duplicate index.
  static std::map<int, std::pair<bool, bool>> Outcomes(const fs::path& dir) {
    std::map<int, std::pair<bool, bool>> out;
    for (const auto& e : ReadEpisodes(dir)) {
      const bool inserted =
          out.emplace(e["index"].get<int>(),
                      std::make_pair(e["success"].get<bool>(), !e["error"].is_null()))
              .second;
      EXPECT_TRUE(inserted) << "episode " << e["index"] << " recorded twice in " << dir;
    }
    return out;
  }

  fs::path dir_;
};

TEST_F(EvaluateTest, AFrontOnlySweepWritesFrontOnlyVideos) {
  // observation.wrist false renders no wrist view: the video tiles front | front cue (it used
  // to stop the run with "heights differ"), and a 64-px plucker_64 cue is not drawn into it.
  Json sweep = core::ReadJsonFile(core::ResourceRoot() / "tasks/sweeps/pick_up_bowl_4x4.json");
  sweep["grid"]["nx"] = 1;
  sweep["grid"]["ny"] = 1;
  sweep["repeats"] = 1;
  sweep["max_steps"] = 5;
  sweep["observation"]["wrist"] = false;
  const fs::path sweep_file = dir_ / "front_only.json";
  std::ofstream(sweep_file) << sweep.dump();
  auto zero = Server({"--policy", "zero"});
  const auto r = Eval(zero.url(), dir_ / "run", {"--video", "all", "--cues", "axis_cue,plucker_64"},
                      sweep_file.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto probe = testing::RunProcess(
      {"/usr/bin/python3", "-c",
       "import cv2,sys; c=cv2.VideoCapture(sys.argv[1]); n=0; w=0\n"
       "while True:\n ok,f=c.read()\n if not ok: break\n n+=1; w=f.shape[1]\nprint(n, w)",
       (dir_ / "run" / "videos" / "episode_0.mp4").string()});
  EXPECT_EQ(probe.out, "5 512\n") << probe.err;  // 5 steps, two 256-px images
}

TEST_F(EvaluateTest, OracleSucceedsZeroFailsAndTheReportCountsTheEpisodes) {
  auto oracle = Server({"--policy", "oracle", "--target", "bowl"});
  const auto r = Eval(oracle.url(), dir_ / "oracle", {"--privileged", "--video", "failures"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json report = core::ReadJsonFile(dir_ / "oracle" / "report.json");
  EXPECT_GE(report["overall"]["success_rate"].get<double>(), kMinOracleRate);
  EXPECT_TRUE(fs::exists(dir_ / "oracle" / "heatmap_+0.png"));
  int oracle_videos = 0;
  if (fs::exists(dir_ / "oracle" / "videos")) {
    for (const auto& f : fs::directory_iterator(dir_ / "oracle" / "videos")) {
      (void)f;
      ++oracle_videos;
    }
  }
  EXPECT_EQ(oracle_videos, 16 - report["overall"]["successes"].get<int>());  // failures only

  // The report's numbers are a count over episodes.jsonl.
  int n = 0, k = 0, inside = 0;
  std::map<std::pair<int, int>, int> cells;
  for (const auto& e : ReadEpisodes(dir_ / "oracle")) {
    ++n;
    k += e["success"].get<bool>();
    inside += e["in_distribution"].get<bool>();
    ++cells[{e["cell"][0].get<int>(), e["cell"][1].get<int>()}];
  }
  EXPECT_EQ(n, 16);
  // Every record carries the task's stages (tasks/stages/pick_up_bowl.json: reach, contact); a
  // success reached both, in order, and success is success_once.
  const Json config = core::ReadJsonFile(dir_ / "oracle" / "config.json");
  EXPECT_EQ(config["stages"]["names"], Json({"reach", "contact"}));
  EXPECT_EQ(config["stages"]["file"], "tasks/stages/pick_up_bowl.json");
  for (const auto& e : ReadEpisodes(dir_ / "oracle")) {
    ASSERT_EQ(e["stages"].size(), 2u) << e.dump();
    EXPECT_EQ(e["success_once"], e["success"]);
    if (!e["success"].get<bool>()) continue;
    EXPECT_EQ(e["furthest_stage"], "contact");
    EXPECT_EQ(e["furthest_stage_index"], 1);
    EXPECT_LE(e["stages"][0]["first_step"].get<int>(), e["stages"][1]["first_step"].get<int>());
    // The contact stage is the task's success, counted in steps executed before it (the
    // record's success_step counts the step itself).
    EXPECT_EQ(e["stages"][1]["first_step"].get<int>() + 1, e["success_step"].get<int>());
    EXPECT_TRUE(e["success_at_end"].get<bool>()) << "the episode stops at success";
  }
  EXPECT_EQ(report["overall"]["episodes"].get<int>(), n);
  EXPECT_EQ(report["overall"]["successes"].get<int>(), k);
  EXPECT_EQ(report["in_distribution"]["episodes"].get<int>(), inside);
  EXPECT_EQ(report["novel"]["episodes"].get<int>(), n - inside);
  EXPECT_EQ(report["per_cell"].size(), cells.size());
  EXPECT_EQ(report["per_azimuth"]["+0"]["successes"].get<int>(), k);
  const auto [lo, hi] = Wilson95(k, n);
  EXPECT_DOUBLE_EQ(report["overall"]["wilson95"][0].get<double>(), lo);
  EXPECT_DOUBLE_EQ(report["overall"]["wilson95"][1].get<double>(), hi);

  auto zero = Server({"--policy", "zero"});
  const auto z = Eval(zero.url(), dir_ / "zero", {"--video", "failures"});
  ASSERT_EQ(z.exit_code, 0) << z.err;
  // Every failed episode has a video: front | wrist | front cue | wrist cue, one frame a step.
  const auto probe = testing::RunProcess(
      {"/usr/bin/python3", "-c",
       "import cv2,sys; c=cv2.VideoCapture(sys.argv[1]); n=0; w=0\n"
       "while True:\n ok,f=c.read()\n if not ok: break\n n+=1; w=f.shape[1]\nprint(n, w)",
       (dir_ / "zero" / "videos" / "episode_0.mp4").string()});
  EXPECT_EQ(probe.out, "80 1024\n") << probe.err;  // max_steps 80, four 256-px views
  // Each frame carries a caption strip with the stage reached so far: dark at its left end
  // (before the text), with the light text in it, and the views below it.
  const auto strip = testing::RunProcess(
      {"/usr/bin/python3", "-c",
       "import cv2,sys; c=cv2.VideoCapture(sys.argv[1]); ok,f=c.read()\n"
       "print(int(f[2:16, 0:4].mean()), int(f[0:18, 0:300].max()), int(f[40:80].mean()))",
       (dir_ / "zero" / "videos" / "episode_0.mp4").string()});
  int left = 0, brightest = 0, below = 0;
  ASSERT_EQ(std::sscanf(strip.out.c_str(), "%d %d %d", &left, &brightest, &below), 3) << strip.err;
  constexpr int kDarkStrip = 60, kTextLevel = 180;  // 8-bit levels (the strip is 24, H.264 blurs)
  EXPECT_LT(left, kDarkStrip);
  EXPECT_GT(brightest, kTextLevel);
  EXPECT_GT(below, kDarkStrip) << "the front view below the strip";
  EXPECT_FALSE(fs::exists(dir_ / "zero" / "videos" / "episode_0.partial.mp4"));
  const Json zr = core::ReadJsonFile(dir_ / "zero" / "report.json");
  EXPECT_EQ(zr["overall"]["successes"].get<int>(), 0);
  EXPECT_EQ(zr["overall"]["episodes"].get<int>(), 16);
  for (const auto& e : ReadEpisodes(dir_ / "zero")) {
    EXPECT_TRUE(e["furthest_stage"].is_null()) << e.dump();
    EXPECT_EQ(e["furthest_stage_index"], -1);
    EXPECT_FALSE(e["success_at_end"].get<bool>());
    for (const auto& st : e["stages"]) EXPECT_TRUE(st["first_step"].is_null()) << e.dump();
  }

  // compare writes a difference heatmap and a table.
  const auto c = testing::RunProcess({AXISBENCH_BINARY, "report", (dir_ / "zero").string(),
                                      "--compare", (dir_ / "oracle").string()});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(fs::exists(dir_ / "zero" / "compare_+0.png"));
  std::ifstream md(dir_ / "zero" / "compare.md");
  const std::string table((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(table.find("| +0 | 0/16 (0%) |"), std::string::npos) << table;
}

// A sweep without a grid: placements from the task's training regions, no heatmap, a report
// and a comparison all the same.
TEST_F(EvaluateTest, SweepWithoutAGridEvaluatesTheTrainingDistribution) {
  constexpr int kEpisodes = 6;
  const fs::path sweep = dir_ / "training.json";
  Json spec = Json::object();
  spec["name"] = "training";
  spec["repeats"] = kEpisodes;
  spec["max_steps"] = 60;
  core::WriteJsonFile(sweep, spec);
  auto oracle = Server({"--policy", "oracle", "--target", "bowl"});
  const auto r = Eval(oracle.url(), dir_ / "oracle", {"--privileged"}, sweep.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json report = core::ReadJsonFile(dir_ / "oracle" / "report.json");
  EXPECT_GE(report["overall"]["success_rate"].get<double>(), kMinOracleRate);
  EXPECT_EQ(report["overall"]["episodes"].get<int>(), kEpisodes);
  EXPECT_EQ(report["in_distribution"]["episodes"].get<int>(), kEpisodes);
  EXPECT_EQ(report["novel"]["episodes"].get<int>(), 0);
  EXPECT_FALSE(report["config"]["sweep"].contains("grid"));
  EXPECT_FALSE(fs::exists(dir_ / "oracle" / "heatmap_+0.png"));
  EXPECT_TRUE(fs::exists(dir_ / "oracle" / "report.html"));
  std::set<std::pair<double, double>> xy;
  for (const auto& e : ReadEpisodes(dir_ / "oracle")) {
    xy.insert({e["xy"][0].get<double>(), e["xy"][1].get<double>()});
  }
  EXPECT_EQ(xy.size(), static_cast<size_t>(kEpisodes));  // a fresh draw each episode

  auto zero = Server({"--policy", "zero"});
  ASSERT_EQ(Eval(zero.url(), dir_ / "zero", {}, sweep.string()).exit_code, 0);
  const auto c = testing::RunProcess({AXISBENCH_BINARY, "report", (dir_ / "zero").string(),
                                      "--compare", (dir_ / "oracle").string()});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_FALSE(fs::exists(dir_ / "zero" / "compare_+0.png"));
  std::ifstream md(dir_ / "zero" / "compare.md");
  const std::string table((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(table.find("| +0 | 0/6 (0%) | " + std::to_string(report["overall"]["successes"].get<int>()) + "/6"),
            std::string::npos) << table;
}

TEST_F(EvaluateTest, WorkersAndShardsGiveIdenticalOutcomes) {
  auto noise = Server({"--policy", "oracle", "--target", "bowl"});
  ASSERT_EQ(Eval(noise.url(), dir_ / "one", {"--privileged"}).exit_code, 0);
  const auto two = Eval(noise.url(), dir_ / "two", {"--privileged", "--workers", "2"});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  ASSERT_EQ(Eval(noise.url(), dir_ / "s0", {"--privileged", "--shard", "0/2"}).exit_code, 0);
  ASSERT_EQ(Eval(noise.url(), dir_ / "s1", {"--privileged", "--shard", "1/2"}).exit_code, 0);
  EXPECT_EQ(Outcomes(dir_ / "s0").size(), 8u);
  const auto merged = testing::RunProcess({AXISBENCH_BINARY, "report", (dir_ / "s0").string(),
                                           (dir_ / "s1").string(), "--out",
                                           (dir_ / "merged").string()});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const auto one = Outcomes(dir_ / "one");
  EXPECT_EQ(one.size(), 16u);
  EXPECT_EQ(Outcomes(dir_ / "two"), one);
  EXPECT_EQ(Outcomes(dir_ / "merged"), one);
  // Steps too, not just outcomes: the same episode is the same rollout.
  std::map<int, int> steps_one, steps_two;
  for (const auto& e : ReadEpisodes(dir_ / "one")) steps_one[e["index"]] = e["steps"];
  for (const auto& e : ReadEpisodes(dir_ / "two")) steps_two[e["index"]] = e["steps"];
  EXPECT_EQ(steps_one, steps_two);
}

TEST_F(EvaluateTest, BadEpisodesAreRecordedAsErrorsAndTheSweepGoesOn) {
  struct Case {
    std::string fault, message;
  };
  for (const Case& c : {Case{"nan", "NaN in actions"}, Case{"bad-shape", "actions"},
                        Case{"text-error", "Traceback"}, Case{"hang", "no reply within"}}) {
    // The fault hits the 3rd request only.
    auto server = Server({"--policy", "zero", "--fault", c.fault, "--fault-after", "2",
                          "--fault-count", "1"});
    const fs::path out = dir_ / c.fault;
    const auto r = Eval(server.url(), out);
    ASSERT_EQ(r.exit_code, 0) << c.fault << ": " << r.err;
    const auto outcomes = Outcomes(out);
    EXPECT_EQ(outcomes.size(), 16u) << c.fault;
    int errors = 0;
    for (const auto& e : ReadEpisodes(out)) {
      if (e["error"].is_null()) continue;
      ++errors;
      EXPECT_NE(e["error"].get<std::string>().find(c.message), std::string::npos)
          << c.fault << ": " << e["error"];
    }
    EXPECT_EQ(errors, 1) << c.fault;
    const Json report = core::ReadJsonFile(out / "report.json");
    EXPECT_EQ(report["overall"]["errors"].get<int>(), 1);
    EXPECT_EQ(report["overall"]["episodes"].get<int>(), 15);  // errors are not failures
  }
}

TEST_F(EvaluateTest, ServerKilledMidSweepThenRerunFinishesEveryEpisodeOnce) {
  const fs::path out = dir_ / "run";
  {
    auto server = Server({"--policy", "zero"});
    // Kill the server once a few episodes are on disk; the sweep notices, records the
    // affected episodes as errors and stops with a message.
    std::thread killer([&] {
      for (int i = 0; i < 1000 && ReadEpisodes(out).size() < 3; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      server.Kill();
    });
    const auto r = Eval(server.url(), out);
    killer.join();
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("eval stopped early"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("rerun with the same --out"), std::string::npos) << r.err;
  }
  const auto partial = Outcomes(out);
  EXPECT_LT(partial.size(), 16u);
  int errors = 0, successes = 0;
  for (const auto& [i, o] : partial) {
    errors += o.second;
    successes += o.first;
  }
  EXPECT_GE(errors, 1);  // recorded as errors, not as failures
  const Json report = core::ReadJsonFile(out / "report.json");
  EXPECT_EQ(report["overall"]["errors"].get<int>(), errors);
  EXPECT_EQ(report["overall"]["episodes"].get<int>() + errors, static_cast<int>(partial.size()));

  auto fresh = Server({"--policy", "zero"});
  const auto r2 = Eval(fresh.url(), out);
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto all = Outcomes(out);
  EXPECT_EQ(all.size(), 16u);
  for (const auto& [i, o] : all) EXPECT_FALSE(o.second) << "episode " << i << " still an error";
}

TEST_F(EvaluateTest, HarnessKilledMidSweepThenRerunFinishesEveryEpisodeOnce) {
  auto server = Server({"--policy", "zero"});
  const fs::path out = dir_ / "run";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string task = (core::ResourceRoot() / "tasks/pick_up_bowl.json").string();
    const std::string sweep = (core::ResourceRoot() / "tasks/sweeps/pick_up_bowl_4x4.json").string();
    execl(AXISBENCH_BINARY, "axisbench", "eval", "--task", task.c_str(), "--sweep", sweep.c_str(),
          "--policy", server.url().c_str(), "--out", out.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once a few episodes are on disk (within 60 s: a loaded 2-core machine running the
  // suite with ctest -j2 took over 6 s for four episodes).
  for (int i = 0; i < 6000 && ReadEpisodes(out).size() < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const size_t before = ReadEpisodes(out).size();
  EXPECT_GE(before, 4u);
  EXPECT_LT(before, 16u);
  const auto r = Eval(server.url(), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Outcomes(out).size(), 16u);
}

TEST_F(EvaluateTest, ARunDirectoryHoldsOneRunAtATime) {
  const fs::path out = dir_ / "run";
  {
    const RunLock first(out);
    const std::string message = MessageOf([&] { RunLock second(out); });
    EXPECT_NE(message.find("another run is writing there (pid " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << message;
  }
  EXPECT_NO_THROW(RunLock again(out));  // released with its holder
}

// A worker keeps one world per slot and resets it for each episode: that must step bit for bit
// as a fresh world of the episode's placement would. The scripted expert (no rendering) on
// sampled placements of a task with a loose object and one with an articulated one: success,
// steps, executed actions and the final state agree exactly, episode after episode.
TEST(WorldReuseTest, EpisodesOnOneResetWorldEndAsOnFreshWorlds) {
  constexpr int kEpisodes = 4;
  for (const char* name : {"tasks/pick_up_bowl.json", "tasks/open_drawer.json"}) {
    const task::TaskSpec task = task::LoadTask(core::ResolveResource(name));
    const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task));
    Observer observer(task, model->VisualModel());
    EpisodeOptions options;
    options.render = false;
    options.build_observation = false;
    const auto run = [&](sim::World& world, uint64_t seed) {
      observer.SetEpisode(0.0, {}, seed);
      ExpertPolicy expert(task, world, seed);
      return RunEpisode(world, observer, expert, task, options);
    };
    sim::World reused(model, task::SimPlacement(task, task::DefaultPlacement(task)));
    for (int i = 0; i < kEpisodes; ++i) {
      core::Rng rng = core::Rng::ForEpisode(11, static_cast<uint64_t>(i));
      const sim::Placement placement =
          task::SimPlacement(task, task::SampleInitialPlacement(task, rng));
      sim::World fresh(model, placement);
      const EpisodeStats a = run(fresh, i);
      reused.Reset(placement);
      const EpisodeStats b = run(reused, i);
      const std::string where = std::string(name) + " episode " + std::to_string(i);
      EXPECT_TRUE(a.error.empty() && b.error.empty()) << where;
      EXPECT_EQ(a.success, b.success) << where;
      EXPECT_EQ(a.steps, b.steps) << where;
      EXPECT_EQ(a.success_step, b.success_step) << where;
      EXPECT_EQ(a.actions_hash, b.actions_hash) << where;
      EXPECT_EQ(fresh.GetState(), reused.GetState()) << where;  // every entry, exactly
      EXPECT_GT(a.steps, 0) << where;
    }
  }
}

// The same through the worker loop: the records `eval` writes (one worker, one slot, its world
// reset for each episode) are those of each episode run alone on a fresh world.
TEST_F(EvaluateTest, RecordsOfAWorkersResetWorldAreThoseOfFreshWorlds) {
  constexpr int kEpisodes = 3;
  EvalOptions o;
  o.task = core::ResolveResource("tasks/pick_up_bowl.json");
  o.sweep = core::ResolveResource("tasks/sweeps/pick_up_bowl_4x4.json");
  o.out = dir_ / "expert";
  o.limit = kEpisodes;
  o.progress = false;
  o.episode_policy = [](const sim::World& world, const task::TaskSpec& task, uint64_t seed) {
    return std::make_unique<ExpertPolicy>(task, world, seed);
  };
  RunEvaluation(o, {});  // before this process holds an EGL context: the worker forks
  const std::vector<Json> records = ReadEpisodes(o.out);
  ASSERT_EQ(records.size(), static_cast<size_t>(kEpisodes));

  const task::TaskSpec task = task::LoadTask(o.task);
  const SweepSpec sweep = LoadSweep(o.sweep);
  const EpisodePlan plan = SweepPlan(task, sweep);
  const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(task));
  Observer observer(task, model->VisualModel(), plan.observation);
  for (const Json& record : records) {
    const int index = record["index"].get<int>();
    const EpisodeSetup setup = plan.setup(index);
    sim::World world(model, task::SimPlacement(task, setup.placement));
    observer.SetEpisode(setup.azimuth_offset_deg, setup.camera_errors);
    ExpertPolicy expert(task, world, setup.seed);
    EpisodeOptions options;
    options.max_steps = plan.max_steps;
    options.replan_steps = plan.replan_steps;
    options.episode_id = index;
    const EpisodeStats s = RunEpisode(world, observer, expert, task, options);
    EXPECT_EQ(record["success"].get<bool>(), s.success) << index;
    EXPECT_EQ(record["steps"].get<int>(), s.steps) << index;
    EXPECT_EQ(record["success_step"].get<int>(), s.success_step) << index;
    EXPECT_EQ(record["actions_hash"].get<std::string>(), HashHex(s.actions_hash)) << index;
  }
}

}  // namespace
}  // namespace axisbench::rollout
