#pragma once
// What a result was computed on, recorded in every run's config.json (and so report.json).

#include "axisbench/core/json.hpp"

namespace axisbench::rollout {

// core::DescribeHost() (CPU model and vector extensions, harness version) plus "physics"
// (sim::PhysicsEngine()) and "rasterizer_vector_width" (render::PinRasterizerCodeGeneration(),
// which this call applies, so that worker processes started after it inherit the pin).
core::Json DescribeRunHost();

}  // namespace axisbench::rollout
