#include "axisbench/eval/bench_render.hpp"

#include "axisbench/core/camera.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/sim/bench_physics.hpp"

namespace axisbench::eval {

ObservationBenchResult BenchObservations(const ObservationBenchOptions& options) {
  sim::World world(sim::BenchScene());
  core::Camera front;
  front.intrinsics =
      core::Intrinsics::FromVerticalFov(options.front_fovy_deg, options.width, options.height);
  front.X_WC = core::OrbitCamera({0.5, 0.0, 0.05}, 1.2, 0.0, 35.0);
  core::Camera wrist;
  wrist.intrinsics =
      core::Intrinsics::FromVerticalFov(options.wrist_fovy_deg, options.width, options.height);

  std::vector<render::BenchObservation> stream;
  for (int i = 0; i < options.frames; ++i) {
    world.Step(sim::BenchAction(i));
    wrist.X_WC = world.LinkPose("wrist_camera");
    stream.push_back({world.VisualFrame(), {front, wrist}, world.TcpPose().translation()});
  }
  const core::VisualModel model = world.VisualModel();
  render::Renderer renderer(model);
  const cue::CueConfig cue_config;
  std::vector<core::Image> cues(2);
  auto draw_cues = [&](const render::BenchObservation& obs, std::span<const render::RenderOutput>) {
    for (size_t v = 0; v < obs.cameras.size(); ++v) {
      const auto geometry = cue::ComputeCueGeometry(obs.cameras[v], obs.p_W_tcp, cue_config);
      cue::DrawCue(geometry, cue_config, nullptr, &cues[v]);
    }
  };
  ObservationBenchResult result;
  result.render = render::BenchRenderViews(renderer, stream, options.timing, draw_cues);
  result.device = renderer.context().description();
  result.shapes = static_cast<int>(model.shapes.size());
  return result;
}

}  // namespace axisbench::eval
