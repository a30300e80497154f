#include "axisbench/eval/bench_render.hpp"

#include "axisbench/core/camera.hpp"
#include <algorithm>

#include "axisbench/cue/cue.hpp"
#include "axisbench/eval/observer.hpp"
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
  std::vector<core::Pose> tcp;  // per observation of the stream
  std::vector<double> opening;
  std::vector<std::vector<Eigen::Vector3d>> history;  // the TCP's recent positions
  int history_length = 1;
  bool depth = false;
  for (const auto& c : options.cues) {
    history_length = std::max(history_length, c.needs().history);
    depth = depth || c.needs().depth;
  }
  std::vector<Eigen::Vector3d> recent;
  for (int i = 0; i < options.frames; ++i) {
    world.Step(sim::BenchAction(i));
    wrist.X_WC = world.LinkPose("wrist_camera");
    stream.push_back({world.VisualFrame(), {front, wrist}, world.TcpPose().translation()});
    tcp.push_back(world.TcpPose());
    opening.push_back(GripperOpening(world));
    recent.push_back(world.TcpPose().translation());
    if (static_cast<int>(recent.size()) > history_length) recent.erase(recent.begin());
    history.push_back(recent);
  }
  const core::VisualModel model = world.VisualModel();
  render::Renderer renderer(model);
  std::vector<std::vector<cue::CueOutput>> outputs(2, std::vector<cue::CueOutput>(options.cues.size()));
  auto compute_cues = [&](const render::BenchObservation& obs,
                          std::span<const render::RenderOutput> views) {
    const size_t k = static_cast<size_t>(&obs - stream.data());
    for (size_t v = 0; v < obs.cameras.size(); ++v) {
      cue::CueInputs in;
      in.camera = obs.cameras[v];
      in.X_W_tcp = tcp[k];
      in.gripper_opening = opening[k];
      in.rgb = &views[v].rgb;
      in.depth = views[v].depth;
      in.tcp_history = history[k];
      for (size_t c = 0; c < options.cues.size(); ++c) {
        cue::ComputeCue(options.cues[c], in, &outputs[v][c]);
      }
    }
  };
  render::RenderBenchOptions timing = options.timing;
  timing.depth = depth;
  ObservationBenchResult result;
  result.render = render::BenchRenderViews(renderer, stream, timing, compute_cues);
  result.device = renderer.context().description();
  result.shapes = static_cast<int>(model.shapes.size());
  return result;
}

}  // namespace axisbench::eval
