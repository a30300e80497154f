#include "axisbench/cue/axis_cue.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/cue.hpp"
#include "draw.hpp"
#include "fields.hpp"

namespace axisbench::cue {
namespace {

using Eigen::Vector2d;

using draw::ClipSegment;
using draw::Fixed;
using draw::kShift;
constexpr int kLineType = cv::LINE_8;

// The one field list of AxisCueConfig: parse, validate and write all come from it.
constexpr double kMaxPixels = 10000.0;  // plausibility bound of pixel parameters
constexpr double kMaxMetres = 100.0;    // of lengths in metres
const core::FieldList<AxisCueConfig>& Fields() {
  using C = AxisCueConfig;
  static const core::FieldList<C> list =
      fields::CueFieldList<C>()
          .Choice("anchor", &C::anchor, {{CueAnchor::kEef, "eef"}, {CueAnchor::kCenter, "center"}},
                  "arrows start at the TCP pixel or the image centre")
          .Bool("normalize", &C::normalize, "every arrow length_px long")
          .Choice("inject", &C::inject,
                  {{CueInject::kConcat, "concat"}, {CueInject::kOverlay, "overlay"}},
                  "own black image, or drawn onto the RGB")
          .Number("length_px", &C::length_px, core::Range::Positive(kMaxPixels), "px")
          .Number("metres_per_arrow", &C::metres_per_arrow, core::Range::Positive(kMaxMetres), "m")
          .Int("thickness_px", &C::thickness_px, 1, 100, "px")
          .Number("tip_px", &C::tip_px, core::Range::Closed(0.0, kMaxPixels), "px")
          .Number("epsilon_m", &C::epsilon_m, core::Range::Positive(kMaxMetres), "m")
          .Number("min_projected_px", &C::min_projected_px, core::Range::Closed(0.0, kMaxPixels),
                  "px");
  return list;
}

}  // namespace

void ValidateAxisCueConfig(const AxisCueConfig& c, const std::string& where) {
  Fields().Validate(c, where);
}

namespace {

// Draws one arrow into a single-channel plane. The segment is first clipped to the image
// grown by the tip and thickness (so OpenCV's fixed-point coordinates cannot overflow for a
// TCP far outside the view); the head is drawn only when the true end survives the clip.
void DrawArrow(cv::Mat& plane, const Vector2d& from, const Vector2d& to, const AxisCueConfig& c) {
  const double margin = c.tip_px + c.thickness_px + 2.0;
  const Vector2d lo(-margin, -margin), hi(plane.cols - 1 + margin, plane.rows - 1 + margin);
  Vector2d a = from, b = to;
  if (!ClipSegment(a, b, lo, hi)) return;
  const bool head = b == to;
  const double length = (b - a).norm();
  const double full_length = (to - from).norm();
  const cv::Scalar on(255);
  if (!head || length == 0.0) {
    cv::line(plane, Fixed(a), Fixed(b), on, c.thickness_px, kLineType, kShift);
    return;
  }
  // arrowedLine sizes the head as a fraction of the (clipped) segment it is given.
  const double tip = std::min(c.tip_px, 0.5 * full_length);
  cv::arrowedLine(plane, Fixed(a), Fixed(b), on, c.thickness_px, kLineType, kShift, tip / length);
}

}  // namespace

namespace {

// ComputeCueGeometry of a validated config.
CueGeometry Geometry(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp,
                     const AxisCueConfig& config) {
  CueGeometry g;
  g.width = camera.intrinsics.width;
  g.height = camera.intrinsics.height;
  const auto tcp = camera.Project(p_W_tcp);
  if (!tcp) {
    g.tcp_behind_camera = true;
    return g;  // every axis stays kTcpBehindCamera
  }
  g.tcp_px = *tcp;
  g.origin_px = config.anchor == CueAnchor::kCenter
                    ? Vector2d(0.5 * (g.width - 1), 0.5 * (g.height - 1))
                    : *tcp;
  g.origin_in_image = g.origin_px.x() >= -0.5 && g.origin_px.y() >= -0.5 &&
                      g.origin_px.x() <= g.width - 0.5 && g.origin_px.y() <= g.height - 0.5;
  for (int k = 0; k < 3; ++k) {
    AxisArrow& arrow = g.axes[k];
    const auto end = camera.Project(p_W_tcp + config.epsilon_m * Eigen::Vector3d::Unit(k));
    if (!end) {
      arrow.status = AxisStatus::kEndBehindCamera;
      continue;
    }
    const Vector2d du = *end - *tcp;
    arrow.projected_px = du.norm();
    if (!(arrow.projected_px >= config.min_projected_px) || arrow.projected_px == 0.0) {
      arrow.status = AxisStatus::kAlongViewRay;
      continue;
    }
    arrow.direction = du / arrow.projected_px;
    arrow.length_px = config.normalize
                          ? config.length_px
                          : arrow.projected_px / config.epsilon_m * config.metres_per_arrow;
    arrow.end_px = g.origin_px + arrow.length_px * arrow.direction;
    arrow.status = AxisStatus::kDrawn;
  }
  return g;
}

}  // namespace

CueGeometry ComputeCueGeometry(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp,
                               const AxisCueConfig& config) {
  ValidateAxisCueConfig(config);
  return Geometry(camera, p_W_tcp, config);
}

void DrawCue(const CueGeometry& geometry, const AxisCueConfig& config, const core::Image* rgb,
             core::Image* out) {
  AXB_CHECK(out != nullptr, "DrawCue needs an output image");
  const int w = geometry.width, h = geometry.height;
  const bool overlay = config.inject == CueInject::kOverlay;
  if (overlay && (rgb == nullptr || rgb->width != w || rgb->height != h ||
                  rgb->data.size() != static_cast<size_t>(w) * h * 3)) {
    throw InputError("cue overlay needs the view's RGB image of " + std::to_string(w) + "x" +
                     std::to_string(h) + " pixels");
  }
  out->Resize(w, h);
  if (overlay) {
    std::memcpy(out->data.data(), rgb->data.data(), out->data.size());
  } else {
    std::fill(out->data.begin(), out->data.end(), uint8_t{0});
  }
  if (geometry.tcp_behind_camera || w == 0 || h == 0) return;

  // One plane per axis so that crossing arrows keep their own channel.
  cv::Mat planes[3];
  bool any = false;
  for (int k = 0; k < 3; ++k) {
    planes[k] = cv::Mat::zeros(h, w, CV_8UC1);
    const AxisArrow& a = geometry.axes[k];
    if (a.status != AxisStatus::kDrawn) continue;
    DrawArrow(planes[k], geometry.origin_px, a.end_px, config);
    any = true;
  }
  if (!any) return;
  for (int y = 0; y < h; ++y) {
    const uint8_t* r = planes[0].ptr<uint8_t>(y);
    const uint8_t* g = planes[1].ptr<uint8_t>(y);
    const uint8_t* b = planes[2].ptr<uint8_t>(y);
    uint8_t* px = out->Pixel(0, y);
    for (int x = 0; x < w; ++x, px += 3) {
      if (overlay && (r[x] | g[x] | b[x]) == 0) continue;
      px[0] = r[x];
      px[1] = g[x];
      px[2] = b[x];
    }
  }
}

AxisCueResult MakeAxisCue(const core::Camera& camera, const Eigen::Vector3d& p_W_tcp,
                      const AxisCueConfig& config, const core::Image* rgb) {
  AxisCueResult result;
  result.geometry = ComputeCueGeometry(camera, p_W_tcp, config);
  DrawCue(result.geometry, config, rgb, &result.image);
  return result;
}

const CueType& AxisCueType() {
  static const CueType row = [] {
    TypedCueType<AxisCueConfig> t;
    t.name = "axis";
    AxisCueConfig overlay, center, raw;
    overlay.inject = CueInject::kOverlay;
    center.anchor = CueAnchor::kCenter;
    raw.normalize = false;
    t.presets = {{"axis_cue", AxisCueConfig{}},
                 {"axis_overlay", overlay},
                 {"axis_center", center},
                 {"axis_raw", raw}};
    fields::SetFieldFunctions(&t, Fields());
    t.format = [](const AxisCueConfig& c) {
      return CueFormat{CueDtype::kUint8, 3,
                       c.inject == CueInject::kOverlay ? CueKind::kOverlay : CueKind::kImage};
    };
    t.needs = [](const AxisCueConfig& c) {
      return CueNeeds{.rgb = c.inject == CueInject::kOverlay};
    };
    t.compute = [](const AxisCueConfig& c, const CueInputs& in, CueOutput* out) {
      DrawCue(Geometry(in.camera, in.X_W_tcp.translation(), c), c, in.rgb, &out->image);
    };
    return MakeCueType(std::move(t));
  }();
  return row;
}

}  // namespace axisbench::cue
