#pragma once
// The observation benchmark: front + wrist RGB of the simulated scene plus each view's cues
// (default: AxisGuide), rendered on one thread; depth too when a cue needs it.

#include <vector>

#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/render/bench.hpp"

namespace axisbench::bench {

struct ObservationBenchOptions {
  int width = 256, height = 256;  // both views
  int frames = 64;                // distinct simulated frames, cycled
  double front_fovy_deg = 45.0;
  double wrist_fovy_deg = 70.0;
  render::RenderBenchOptions timing;  // warm-up, observations per repeat, repeats
  std::vector<cue::CueSpec> cues = cue::DefaultCues();  // computed per view per observation
};

struct ObservationBenchResult {
  render::RenderBenchResult render;
  std::string device;  // the EGL device description
  int shapes = 0;
};

// Times the real rollout::Observer (Observer::Observe: both views rendered, their depth too if a cue
// needs it, and every cue of both views) on sim::BenchScene stepped through the benchmark
// motion, its first `frames` states cycled; the stepping is not timed. Throws InputError if
// frames or a timing option is not positive (timing.depth is unused: the cues decide).
ObservationBenchResult BenchObservations(const ObservationBenchOptions& options = {});

}  // namespace axisbench::bench
