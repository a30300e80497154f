#include "axisbench/eval/provenance.hpp"

#include <nlohmann/json.hpp>

#include "axisbench/core/host.hpp"
#include "axisbench/render/egl_context.hpp"
#include "axisbench/sim/engine.hpp"

namespace axisbench::eval {

core::Json DescribeRunHost() {
  core::Json j = core::DescribeHost();
  j["physics"] = sim::PhysicsEngine();
  j["rasterizer_vector_width"] = render::PinRasterizerCodeGeneration();
  return j;
}

}  // namespace axisbench::eval
