#include "axisbench/bench/observation.hpp"

#include <memory>

#include "axisbench/core/error.hpp"
#include "axisbench/render/renderer.hpp"
#include "axisbench/rollout/observer.hpp"
#include "axisbench/sim/bench_physics.hpp"
#include "axisbench/task/task_spec.hpp"

namespace axisbench::bench {

using rollout::ObservationConfig;
using rollout::Observer;

namespace {

// The benchmark scene's cameras as a task states them, so that the real Observer renders them.
task::TaskSpec BenchTask(const ObservationBenchOptions& o) {
  task::TaskSpec task;
  task.name = "bench";
  task.cameras.front.target = {0.5, 0.0, 0.05};
  task.cameras.front.distance = 1.2;
  task.cameras.front.azimuth_deg = 0.0;
  task.cameras.front.elevation_deg = 35.0;
  task.cameras.front.intrinsics = {
      .fov_deg = o.front_fovy_deg, .width = o.width, .height = o.height};
  task.cameras.wrist.link = "wrist_camera";
  task.cameras.wrist.intrinsics = {
      .fov_deg = o.wrist_fovy_deg, .width = o.width, .height = o.height};
  return task;
}

}  // namespace

ObservationBenchResult BenchObservations(const ObservationBenchOptions& options) {
  if (options.frames <= 0) throw InputError("render benchmark: frames must be positive");
  const auto model = std::make_shared<const sim::WorldModel>(sim::BenchScene());
  const task::TaskSpec task = BenchTask(options);
  ObservationConfig config;
  config.cue_list = options.cues;
  Observer observer(task, model->VisualModel(), config);
  sim::World world(model, sim::BenchPlacement());
  // The stream: the first `frames` states of the benchmark motion, cycled; each cycle starts
  // from the reset state with an empty TCP history. Stepping is not timed.
  const size_t frames = static_cast<size_t>(options.frames);
  const auto prepare = [&](size_t k) {
    if (k % frames == 0) {
      world.Reset();
      observer.SetEpisode(0.0, {}, 0);
    }
    world.Step(sim::BenchAction(static_cast<int>(k % frames)));
  };
  const auto observe = [&](size_t) { observer.Observe(world); };
  constexpr int kViews = 2;  // front and wrist
  ObservationBenchResult result;
  result.render = render::TimeObservations(kViews, observe, prepare, options.timing);
  result.render.triangles = observer.renderer().num_triangles();
  result.device = observer.renderer().context().description();
  result.shapes = static_cast<int>(model->VisualModel().shapes.size());
  return result;
}

}  // namespace axisbench::bench
