#include "axisbench/cue/plucker.hpp"

#include <algorithm>
#include <cmath>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/cue.hpp"
#include "fields.hpp"

namespace axisbench::cue {
namespace {

// The one field list of PluckerCueConfig: parse, validate and write all come from it.
constexpr int kMaxPluckerSize = 4096;  // pixels, the edge of a plucker grid
const core::FieldList<PluckerCueConfig>& Fields() {
  static const core::FieldList<PluckerCueConfig> list =
      fields::CueFieldList<PluckerCueConfig>().Int(
          "size_px", &PluckerCueConfig::size_px, 0, kMaxPluckerSize,
          "square grid edge, px (0: the camera's own pixels)");
  return list;
}

}  // namespace

void ComputePluckerRays(const core::Camera& camera, std::vector<float>* out) {
  AXB_CHECK(out != nullptr, "ComputePluckerRays needs an output");
  const core::Intrinsics& k = camera.intrinsics;
  const int w = k.width, h = k.height;
  out->resize(static_cast<size_t>(w) * h * 6);
  const Eigen::Matrix3d R_WC = camera.X_WC.linear();
  const Eigen::Vector3d c_W = camera.X_WC.translation();
  float* p = out->data();
  for (int v = 0; v < h; ++v) {
    const double y = (v - k.cy) / k.fy;
    for (int u = 0; u < w; ++u, p += 6) {
      const Eigen::Vector3d d_W = (R_WC * Eigen::Vector3d((u - k.cx) / k.fx, y, 1.0)).normalized();
      const Eigen::Vector3d m_W = c_W.cross(d_W);
      for (int i = 0; i < 3; ++i) {
        p[i] = static_cast<float>(d_W[i]);
        p[3 + i] = static_cast<float>(m_W[i]);
      }
    }
  }
}

core::Camera PluckerGridCamera(const core::Camera& camera, int size_px) {
  if (size_px < 0) {
    throw InputError("plucker: size_px must be >= 0, got " + std::to_string(size_px));
  }
  if (size_px == 0) return camera;
  core::Camera grid = camera;
  grid.intrinsics = camera.intrinsics.Resized(size_px, size_px);
  return grid;
}

void PluckerDirectionImage(const std::vector<float>& rays, int width, int height,
                           core::Image* out) {
  AXB_CHECK(out != nullptr, "PluckerDirectionImage needs an output");
  if (width < 0 || height < 0 || rays.size() != static_cast<size_t>(width) * height * 6) {
    throw InputError("plucker image: " + std::to_string(rays.size()) + " values, expected " +
                     std::to_string(width) + " x " + std::to_string(height) + " x 6");
  }
  out->Resize(width, height);
  const size_t n = static_cast<size_t>(width) * height;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = std::clamp(static_cast<double>(rays[6 * i + c]), -1.0, 1.0);
      out->data[3 * i + c] = static_cast<uint8_t>(std::lround((d + 1.0) * 127.5));
    }
  }
}

const CueType& PluckerCueType() {
  static const CueType row = [] {
    TypedCueType<PluckerCueConfig> t;
    t.name = "plucker";
    PluckerCueConfig at_64;
    at_64.size_px = 64;  // the bundled BC policy's training resolution
    t.presets = {{"plucker", PluckerCueConfig{}}, {"plucker_64", at_64}};
    fields::SetFieldFunctions(&t, Fields());
    t.format = [](const PluckerCueConfig&) {
      return CueFormat{CueDtype::kFloat32, 6, CueKind::kRays};
    };
    t.needs = [](const PluckerCueConfig&) { return CueNeeds{}; };
    t.compute = [](const PluckerCueConfig& c, const CueInputs& in, CueOutput* out) {
      const core::Camera grid = PluckerGridCamera(in.camera, c.size_px);
      ComputePluckerRays(grid, &out->values);
      out->values_width = grid.intrinsics.width;
      out->values_height = grid.intrinsics.height;
    };
    t.preview = [](const PluckerCueConfig&, const CueOutput& out, core::Image* preview) {
      PluckerDirectionImage(out.values, out.values_width, out.values_height, preview);
    };
    return MakeCueType(std::move(t));
  }();
  return row;
}

}  // namespace axisbench::cue
