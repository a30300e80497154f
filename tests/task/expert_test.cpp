#include "axisbench/task/expert.hpp"

#include <gtest/gtest.h>

#include "expert_episode.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "axisbench/task/success.hpp"
#include "task_fixture.hpp"

namespace axisbench::task {
namespace {

using testing::RunSeeded;
using testing::Shipped;

// Seeds per task in the success-rate test: AXISBENCH_EXPERT_SEEDS, default kCiSeeds (the
// issue's 100-seed table: AXISBENCH_EXPERT_SEEDS=100). AXISBENCH_EXPERT_NOISE_STD (m) adds
// action noise (rotation noise: 5 times that number in rad) to measure noisy demonstrations.
constexpr int kCiSeeds = 20;
constexpr double kMinSuccessRate = 0.95;
constexpr uint64_t kRunSeed = 2024;  // episode seeds are (kRunSeed, index)

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

class ExpertSuccessTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ExpertSuccessTest, SucceedsFromTheTrainingRegions) {
  TaskSpec task = Shipped(GetParam());
  const int seeds = EnvInt("AXISBENCH_EXPERT_SEEDS", kCiSeeds);
  if (const char* noise = std::getenv("AXISBENCH_EXPERT_NOISE_STD"); noise != nullptr) {
    task.expert.noise_std = std::atof(noise);
    task.expert.rotation_noise_std = 5 * task.expert.noise_std;
  }
  int successes = 0;
  long steps = 0;
  std::string failures;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < seeds; ++i) {
    const testing::SeededEpisode r = RunSeeded(task, kRunSeed, i, {.record_states = false});
    successes += r.episode.success;
    steps += static_cast<long>(r.episode.actions.size());
    if (!r.episode.success) {
      std::ostringstream s;
      const Placement& first =
          r.placement.objects.empty() ? r.placement.articulated[0] : r.placement.objects[0];
      s << "episode " << i << ", first thing at (" << first.xy.x() << ", " << first.xy.y() << ")";
      for (const auto& line : r.episode.log) s << "\n  " << line;
      failures += s.str() + "\n";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The table row of the report (timings are printed, never asserted).
  std::printf(
      "expert %-18s noise %.4f m: %3d/%3d succeeded (%5.1f%%), %5.1f steps and %.3f s "
      "per episode\n",
      task.name.c_str(), task.expert.noise_std, successes, seeds, 100.0 * successes / seeds,
      static_cast<double>(steps) / seeds, seconds / seeds);
  EXPECT_GE(successes, static_cast<int>(std::ceil(kMinSuccessRate * seeds))) << failures;
}

INSTANTIATE_TEST_SUITE_P(Tasks, ExpertSuccessTest, ::testing::ValuesIn(testing::ShippedTaskNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// The expert over a grid covering the table (the bowl moved there, everything else at its
// default): AXISBENCH_EXPERT_GRID=pick_up_bowl[,pick_up_bowl_lift,...]; skipped otherwise.
// Prints one row per x (far rows first), '#' success, '.' failure, columns y from +0.5 (left)
// to -0.5 m.
TEST(ExpertGridTest, FullTableGrid) {
  const char* env = std::getenv("AXISBENCH_EXPERT_GRID");
  if (env == nullptr || *env == '\0') GTEST_SKIP() << "set AXISBENCH_EXPERT_GRID=pick_up_bowl";
  std::stringstream names(std::string(env) == "1" ? "pick_up_bowl" : env);
  constexpr double kX0 = 0.15, kX1 = 0.85, kY0 = -0.50, kY1 = 0.50, kPitch = 0.05;  // m
  const int nx = static_cast<int>(std::lround((kX1 - kX0) / kPitch)) + 1;
  const int ny = static_cast<int>(std::lround((kY1 - kY0) / kPitch)) + 1;
  for (std::string name; std::getline(names, name, ',');) {
    const TaskSpec task = Shipped(name);
    const int object = task.ObjectIndex(ExpertRoleOf(task.success, task).object);
    ASSERT_GE(object, 0) << name;
    int successes = 0, inside = 0, inside_successes = 0;
    std::string rows;
    const auto t0 = std::chrono::steady_clock::now();
    for (int ix = nx - 1; ix >= 0; --ix) {
      const double x = kX0 + kPitch * ix;
      char label[16];
      std::snprintf(label, sizeof label, "x=%.2f ", x);
      rows += label;
      for (int iy = ny - 1; iy >= 0; --iy) {
        InitialPlacement p = DefaultPlacement(task);
        p.objects[object].xy = Eigen::Vector2d(x, kY0 + kPitch * iy);
        p.objects[object].yaw = 0.0;
        sim::World world(MakeWorldSpec(task), SimPlacement(task, p));
        const bool ok = RunExpertEpisode(task, world, 0, {.record_states = false}).success;
        successes += ok;
        rows += ok ? '#' : '.';
        bool in_region = false;
        for (const auto& r : task.objects[object].spawn.regions) {
          const Eigen::Vector2d d = (p.objects[object].xy - r.center).cwiseAbs();
          in_region = in_region || (d.array() <= 0.5 * r.extent.array() + 1e-9).all();
        }
        inside += in_region;
        inside_successes += in_region && ok;
      }
      rows += "\n";
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "grid %s: x %.2f..%.2f, y %.2f..%.2f, pitch %.2f m: %d/%d cells succeeded "
        "(%.1f%%; inside training regions %d/%d), %.3f s per episode\n%s",
        name.c_str(), kX0, kX1, kY0, kY1, kPitch, successes, nx * ny, 100.0 * successes / (nx * ny),
        inside_successes, inside, seconds / (nx * ny), rows.c_str());
  }
}

TaskSpec Noisy(TaskSpec task) {
  task.expert.noise_std = 0.002;          // m
  task.expert.rotation_noise_std = 0.01;  // rad
  return task;
}

TEST(ExpertTest, SameSeedSameActionsDifferentSeedDifferentActions) {
  const TaskSpec task = Noisy(Shipped("pick_place_bowl"));
  const auto a = RunSeeded(task, 1, 0).episode;
  const auto b = RunSeeded(task, 1, 0).episode;
  ASSERT_EQ(a.actions.size(), b.actions.size());
  for (size_t t = 0; t < a.actions.size(); ++t) ASSERT_TRUE(a.actions[t] == b.actions[t]) << t;
  EXPECT_EQ(a.states, b.states);
  // Same placement, different noise.
  const InitialPlacement p = RunSeeded(task, 1, 0).placement;
  sim::World w(MakeWorldSpec(task), SimPlacement(task, p));
  const ExpertEpisode c = RunExpertEpisode(task, w, 12345);
  bool differ = c.actions.size() != a.actions.size();
  for (size_t t = 0; !differ && t < a.actions.size(); ++t) differ = !(a.actions[t] == c.actions[t]);
  EXPECT_TRUE(differ);
}

TEST(ExpertTest, SucceedsWithActionNoise) {
  const TaskSpec task = Noisy(Shipped("pick_place_bowl"));
  constexpr int kSeeds = 10;
  int successes = 0;
  for (int i = 0; i < kSeeds; ++i) successes += RunSeeded(task, 77, i).episode.success;
  EXPECT_GE(successes, kSeeds - 1);
}

TEST(ExpertTest, ActionsStayWithinTheWorldsLimits) {
  // The world clips larger actions; the expert never relies on that clipping.
  for (const std::string name : {"pick_place_bowl", "open_drawer"}) {
    const TaskSpec task = Shipped(name);
    const auto ep = RunSeeded(task, 3, 0).episode;
    const sim::ControlConfig limits;
    ASSERT_FALSE(ep.actions.empty());
    for (const sim::Action& a : ep.actions) {
      ASSERT_TRUE(a.allFinite());
      EXPECT_LE(a.head<3>().norm(), limits.max_translation_per_step);
      EXPECT_LE(a.segment<3>(3).norm(), limits.max_rotation_per_step);
      EXPECT_LE(std::abs(a[6]), 1.0);
    }
  }
}

TEST(ExpertTest, PlaceRunsThePhasesInOrder) {
  const TaskSpec task = Shipped("pick_place_bowl");
  const auto ep = RunSeeded(task, 5, 0, {.stop_at_success = false}).episode;
  const std::vector<std::string> order = {
      "approach -> descend", "descend -> close", "close -> lift",      "lift -> carry",
      "carry -> lower",      "lower -> release", "release -> retreat", "retreat -> finished"};
  ASSERT_EQ(ep.log.size(), order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    EXPECT_NE(ep.log[k].find(order[k]), std::string::npos) << ep.log[k];
  }
  EXPECT_TRUE(ep.success);
}

TEST(ExpertTest, DrawerPhasesReachPullAndHold) {
  const auto ep = RunSeeded(Shipped("open_drawer"), 5, 0, {.stop_at_success = false}).episode;
  ASSERT_FALSE(ep.log.empty());
  EXPECT_NE(ep.log.back().find("pull -> hold"), std::string::npos) << ep.log.back();
  EXPECT_TRUE(ep.success);
}

TEST(ExpertTest, APhaseThatRunsOutOfStepsFails) {
  TaskSpec task = Shipped("pick_up_bowl");
  task.expert.max_phase_steps = 3;  // the approach needs more
  const auto ep = RunSeeded(task, 0, 0).episode;
  EXPECT_TRUE(ep.expert_failed);
  EXPECT_FALSE(ep.success);
  EXPECT_NE(ep.log.back().find("-> failed"), std::string::npos);
  EXPECT_LT(static_cast<int>(ep.actions.size()), task.max_steps);  // ends soon after failing
}

TEST(ExpertTest, RecordedStatesReplayExactly) {
  const TaskSpec task = Noisy(Shipped("pick_place_bowl"));
  const testing::SeededEpisode r = RunSeeded(task, 9, 0, {.stop_at_success = false});
  const ExpertEpisode& ep = r.episode;
  ASSERT_EQ(ep.states.size(), ep.actions.size());
  sim::World w(MakeWorldSpec(task), SimPlacement(task, r.placement));
  w.SetState(ep.states[0]);
  SuccessTracker tracker(task);
  for (size_t t = 0; t < ep.actions.size(); ++t) {
    ASSERT_EQ(w.GetState(), ep.states[t]) << "step " << t;
    w.Step(ep.actions[t]);
    tracker.Update(w);
  }
  EXPECT_EQ(tracker.success(), ep.success);
}

}  // namespace
}  // namespace axisbench::task
