#include "axisbench/bench/stages.hpp"

#include <algorithm>
#include <chrono>

#include "axisbench/core/resources.hpp"
#include "axisbench/core/rng.hpp"
#include "axisbench/sim/world.hpp"
#include "axisbench/task/expert.hpp"
#include "axisbench/task/placement.hpp"
#include "axisbench/task/stages.hpp"
#include "axisbench/task/success.hpp"

namespace axisbench::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

std::vector<StageBenchRow> BenchStages(const StageBenchOptions& options) {
  std::vector<std::filesystem::path> tasks = options.tasks;
  if (tasks.empty()) {
    const auto dir = core::ResourceRoot() / "tasks";
    for (const auto& f : std::filesystem::directory_iterator(dir / "stages")) {
      if (f.path().extension() == ".json") tasks.push_back(dir / f.path().filename());
    }
    std::sort(tasks.begin(), tasks.end());
  }
  std::vector<StageBenchRow> rows;
  for (const auto& file : tasks) {
    const task::TaskSpec spec = task::LoadTask(core::ResolveResource(file));
    const task::StageList stages = task::LoadStages(spec);
    const auto model = std::make_shared<const sim::WorldModel>(task::MakeWorldSpec(spec));
    std::vector<double> step_us, stage_us, steps;
    for (int i = 0; i < options.repeats; ++i) {
      core::Rng rng = core::Rng::ForEpisode(options.seed, static_cast<uint64_t>(i));
      const auto placement = task::SampleInitialPlacement(spec, rng);
      sim::World world(model, task::SimPlacement(spec, placement));
      task::Expert expert(spec, rng.NextU64());
      task::SuccessTracker success(spec);
      task::StageTracker tracker(spec, stages);
      tracker.Begin(world);
      Clock::duration in_step{}, in_stages{};
      int t = 0;
      for (; t < spec.max_steps && !success.success(); ++t) {
        const sim::Action a = expert.Act(world);
        const auto t0 = Clock::now();
        world.Step(a);
        const auto t1 = Clock::now();
        success.Update(world);
        const auto t2 = Clock::now();
        tracker.Update(world, success);
        const auto t3 = Clock::now();
        in_step += t1 - t0;
        in_stages += t3 - t2;
      }
      tracker.Finish(world, success);
      step_us.push_back(Us(in_step) / std::max(t, 1));
      stage_us.push_back(Us(in_stages) / std::max(t, 1));
      steps.push_back(t);
    }
    StageBenchRow r;
    r.task = spec.name;
    r.stages = static_cast<int>(stages.stages.size());
    r.steps = static_cast<int>(Median(steps));
    r.step_us = Median(step_us);
    r.stage_us = Median(stage_us);
    r.fraction = r.step_us > 0 ? r.stage_us / r.step_us : 0.0;
    rows.push_back(r);
  }
  return rows;
}

}  // namespace axisbench::bench
