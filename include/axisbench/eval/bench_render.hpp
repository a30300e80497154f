#pragma once
// The observation benchmark: front + wrist RGB of the simulated scene plus both AxisGuide
// cues, rendered on one thread.

#include "axisbench/render/bench.hpp"

namespace axisbench::eval {

struct ObservationBenchOptions {
  int width = 256, height = 256;  // both views
  int frames = 64;                // distinct simulated frames, cycled
  double front_fovy_deg = 45.0;
  double wrist_fovy_deg = 70.0;
  render::RenderBenchOptions timing;
};

struct ObservationBenchResult {
  render::RenderBenchResult render;
  std::string device;  // the EGL device description
  int shapes = 0;
};

// Steps sim::BenchScene through the benchmark motion to record `frames` frames (not timed),
// then times rendering both views and drawing both cues per observation.
ObservationBenchResult BenchObservations(const ObservationBenchOptions& options = {});

}  // namespace axisbench::eval
