#include "axisbench/rollout/provenance.hpp"

#include <nlohmann/json.hpp>

#include "axisbench/core/host.hpp"
#include "axisbench/render/egl_context.hpp"
#include "axisbench/sim/engine.hpp"

namespace axisbench::rollout {

core::Json DescribeRunHost() {
  core::Json j = core::DescribeHost();
  j["physics"] = sim::PhysicsEngine();
  j["rasterizer_vector_width"] = render::PinRasterizerCodeGeneration();
  return j;
}

}  // namespace axisbench::rollout
