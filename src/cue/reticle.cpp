#include "axisbench/cue/reticle.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/cue.hpp"
#include "draw.hpp"
#include "fields.hpp"

namespace axisbench::cue {
namespace {

constexpr int kBisections = 30;  // refinements of the hit along the ray (step / 2^30)

// Depth (camera z) of the scene at the nearest pixel of `px`; nullopt outside the image; 0 for
// background.
std::optional<float> DepthAt(std::span<const float> depth, int w, int h,
                             const Eigen::Vector2d& px) {
  const long u = std::lround(px.x()), v = std::lround(px.y());
  if (u < 0 || v < 0 || u >= w || v >= h) return std::nullopt;
  return depth[static_cast<size_t>(v) * w + static_cast<size_t>(u)];
}

// The one field list of ReticleCueConfig: parse, validate and write all come from it.
constexpr double kMaxPixels = 10000.0;  // plausibility bound of pixel parameters
constexpr double kMaxMetres = 100.0;    // of lengths in metres
const core::FieldList<ReticleCueConfig>& Fields() {
  using C = ReticleCueConfig;
  static const core::FieldList<C> list = [] {
    core::FieldList<C> l = fields::CueFieldList<C>();
    l.Number("max_range_m", &C::max_range_m, core::Range::Positive(kMaxMetres), "m")
        .Number("step_m", &C::step_m, core::Range::Positive(kMaxMetres), "m")
        .Check([](const C& c, const core::FieldScope& scope) {
          if (!(c.step_m <= c.max_range_m)) scope.Fail("step_m", "must not exceed max_range_m");
        })
        .Number("depth_tolerance_m", &C::depth_tolerance_m, core::Range::Closed(0.0, kMaxMetres),
                "m")
        .Int("thickness_px", &C::thickness_px, 1, 100, "px")
        .Number("crosshair_px", &C::crosshair_px, core::Range::Closed(0.0, kMaxPixels), "px");
    fields::Colour(l, "open_rgb", &C::open_rgb, "colour, gripper fully open");
    fields::Colour(l, "closed_rgb", &C::closed_rgb, "colour, gripper fully closed");
    return l;
  }();
  return list;
}

// ComputeReticleGeometry of a validated config.
ReticleGeometry Geometry(const core::Camera& camera, const core::Pose& X_W_tcp,
                         std::span<const float> depth, double gripper_opening,
                         const ReticleCueConfig& config) {
  ReticleGeometry g;
  const int w = camera.intrinsics.width, h = camera.intrinsics.height;
  g.width = w;
  g.height = h;
  if (depth.size() != static_cast<size_t>(w) * h) {
    throw InputError("reticle: depth has " + std::to_string(depth.size()) +
                     " values, the camera's image " + std::to_string(w) + " x " +
                     std::to_string(h));
  }
  const double o = std::clamp(gripper_opening, 0.0, 1.0);
  for (int c = 0; c < 3; ++c) {
    g.rgb[c] = static_cast<uint8_t>(
        std::lround(config.closed_rgb[c] + o * (config.open_rgb[c] - config.closed_rgb[c])));
  }
  const Eigen::Matrix4d T_cw = camera.T_cw();
  const Eigen::Vector3d p0 = X_W_tcp.translation();
  const Eigen::Vector3d a_W = X_W_tcp.linear().col(2);
  const auto start = camera.Project(p0);
  if (!start) {
    g.tcp_behind_camera = true;
    return g;
  }
  g.start_px = *start;
  auto camera_z = [&](const Eigen::Vector3d& p) {
    return T_cw.row(2).head<3>().dot(p) + T_cw(2, 3);
  };
  // Does the ray point at s reach the scene (within `tolerance` in front of it)? nullopt: it
  // does not project into the image.
  auto reaches = [&](double s, double tolerance) -> std::optional<bool> {
    const Eigen::Vector3d p = p0 + s * a_W;
    const double z = camera_z(p);
    if (z < core::kMinProjectionDepth) return std::nullopt;
    const auto d = DepthAt(depth, w, h, camera.ProjectUnchecked(p));
    if (!d) return std::nullopt;
    return *d != 0.0f && z >= static_cast<double>(*d) - tolerance;
  };
  const int steps = static_cast<int>(std::ceil(config.max_range_m / config.step_m));
  double last_inside = 0.0;
  bool any_inside = false;
  for (int i = 0; i <= steps; ++i) {
    const double s = std::min(i * config.step_m, config.max_range_m);
    const auto r = reaches(s, config.depth_tolerance_m);
    if (!r) break;
    if (*r) {
      // The surface itself (no tolerance) between the last sample in front and this one.
      double lo = i == 0 ? s : s - config.step_m, hi = s;
      if (i > 0) {
        for (int b = 0; b < kBisections; ++b) {
          const double mid = 0.5 * (lo + hi);
          const auto rm = reaches(mid, 0.0);
          if (rm && *rm) {
            hi = mid;
          } else {
            lo = mid;
          }
        }
      }
      g.hit = true;
      g.range_m = hi;
      break;
    }
    any_inside = true;
    last_inside = s;
  }
  if (!g.hit) g.range_m = any_inside ? last_inside : 0.0;
  g.end_W = p0 + g.range_m * a_W;
  g.end_px = camera.ProjectUnchecked(g.end_W);
  return g;
}

}  // namespace

void ValidateReticleCueConfig(const ReticleCueConfig& config, const std::string& where) {
  Fields().Validate(config, where);
}

ReticleGeometry ComputeReticleGeometry(const core::Camera& camera, const core::Pose& X_W_tcp,
                                       std::span<const float> depth, double gripper_opening,
                                       const ReticleCueConfig& config) {
  ValidateReticleCueConfig(config);
  return Geometry(camera, X_W_tcp, depth, gripper_opening, config);
}

void DrawReticle(const ReticleGeometry& g, const ReticleCueConfig& config, core::Image* out) {
  AXB_CHECK(out != nullptr, "DrawReticle needs an output image");
  out->Resize(g.width, g.height);
  std::fill(out->data.begin(), out->data.end(), uint8_t{0});
  if (g.tcp_behind_camera || g.width == 0 || g.height == 0) return;
  cv::Mat image(g.height, g.width, CV_8UC3, out->data.data());
  const cv::Scalar colour(g.rgb[0], g.rgb[1], g.rgb[2]);
  draw::Line(image, g.start_px, g.end_px, colour, config.thickness_px);
  if (g.hit && config.crosshair_px > 0) {
    const Eigen::Vector2d dx(config.crosshair_px, 0.0), dy(0.0, config.crosshair_px);
    draw::Line(image, g.end_px - dx, g.end_px + dx, colour, config.thickness_px);
    draw::Line(image, g.end_px - dy, g.end_px + dy, colour, config.thickness_px);
  }
}

const CueType& ReticleCueType() {
  static const CueType row = [] {
    TypedCueType<ReticleCueConfig> t;
    t.name = "reticle";
    t.presets = {{"reticle", ReticleCueConfig{}}};
    fields::SetFieldFunctions(&t, Fields());
    t.format = [](const ReticleCueConfig&) {
      return CueFormat{CueDtype::kUint8, 3, CueKind::kImage};
    };
    t.needs = [](const ReticleCueConfig&) { return CueNeeds{.depth = true}; };
    t.compute = [](const ReticleCueConfig& c, const CueInputs& in, CueOutput* out) {
      if (in.depth.empty()) throw InputError("reticle cue: needs the view's depth");
      DrawReticle(Geometry(in.camera, in.X_W_tcp, in.depth, in.gripper_opening, c), c,
                  &out->image);
    };
    return MakeCueType(std::move(t));
  }();
  return row;
}

}  // namespace axisbench::cue
