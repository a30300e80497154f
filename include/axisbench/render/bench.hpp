#pragma once
// Render throughput measurement, for `axisbench bench render`. One observation = every view
// of one frame rendered (RGB) and read back; the caller may add its own per-observation work
// (the AxisGuide cues, say) through a callback that runs inside the timed loop.

#include <functional>
#include <span>
#include <vector>

#include "axisbench/core/camera.hpp"
#include "axisbench/core/visual.hpp"
#include "axisbench/render/renderer.hpp"

namespace axisbench::render {

// One step of a benchmark stream: the world's poses and the cameras that see it (a wrist
// camera moves with the robot).
struct BenchObservation {
  core::VisualFrame frame;
  std::vector<core::Camera> cameras;
  Eigen::Vector3d p_W_tcp = Eigen::Vector3d::Zero();  // for callers that draw cues
};

struct RenderBenchOptions {
  int warmup_observations = 20;  // rendered before timing starts
  int observations = 200;        // per timed repeat; the stream is cycled if shorter
  int repeats = 5;               // the figure reported is the median over repeats
  bool depth = false;            // also render and read back each view's depth
};

struct RenderBenchResult {
  double observations_per_s = 0.0;  // median over repeats
  double renders_per_s = 0.0;       // views per second, observations_per_s * views
  double ms_per_observation = 0.0;  // 1000 / observations_per_s
  std::vector<double> repeat_observations_per_s;
  int views = 0;
  int observations = 0;  // per repeat
  size_t triangles = 0;  // of the model
};

// Times an observation loop, the one every render benchmark shares: warmup_observations calls
// of observe(k), then `repeats` timed runs of `observations` calls, k counting every call from
// 0 (callers cycle their stream by it). prepare(k), if set, runs before observe(k) outside the
// timing (stepping a simulation, say). Fills the rates, repeat_observations_per_s, `views` and
// `observations`; triangles are the caller's. Throws InputError if `views` or an option is not
// positive (warm-up may be 0).
RenderBenchResult TimeObservations(int views, const std::function<void(size_t k)>& observe,
                                   const std::function<void(size_t k)>& prepare,
                                   const RenderBenchOptions& options);

// Called after each observation's views are read back, inside the timed loop.
using ObservationCallback =
    std::function<void(const BenchObservation& observation, std::span<const RenderOutput> views)>;

// Renders `stream` (cycled) with `renderer`, RGB (and depth if asked), through RenderViews,
// timed by TimeObservations. Throws InputError
// if the stream is empty, its observations have differing numbers of cameras, or an option is
// not positive (warm-up may be 0).
RenderBenchResult BenchRenderViews(Renderer& renderer, std::span<const BenchObservation> stream,
                                   const RenderBenchOptions& options = {},
                                   const ObservationCallback& per_observation = {});

// A stand-in for the benchmark scene until the sim supplies one: a table with legs, a UR5e-
// sized arm of primitive links sweeping through `num_frames` poses, a gripper, three objects
// and a floor (about 40 shapes), seen by a front orbit camera and a wrist camera looking down
// at the TCP, both `width` x `height`.
struct SyntheticScene {
  core::VisualModel model;
  std::vector<BenchObservation> stream;
};
SyntheticScene MakeSyntheticBenchScene(int num_frames = 64, int width = 256, int height = 256);

}  // namespace axisbench::render
