#include "axisbench/cue/trace.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/cue.hpp"
#include "draw.hpp"
#include "fields.hpp"

namespace axisbench::cue {
namespace {

// The one field list of TraceCueConfig: parse, validate and write all come from it.
constexpr int kMaxTraceLength = 10000;  // control steps
const core::FieldList<TraceCueConfig>& Fields() {
  using C = TraceCueConfig;
  static const core::FieldList<C> list = [] {
    core::FieldList<C> l = fields::CueFieldList<C>();
    l.Int("length", &C::length, 1, kMaxTraceLength, "control steps, the current one included")
        .Int("thickness_px", &C::thickness_px, 1, 100, "px")
        .Number("min_brightness", &C::min_brightness, core::Range::Positive(1.0),
                "of the oldest possible segment");
    fields::Colour(l, "rgb", &C::rgb, "colour at full brightness");
    return l;
  }();
  return list;
}

}  // namespace

void ValidateTraceCueConfig(const TraceCueConfig& config, const std::string& where) {
  Fields().Validate(config, where);
}

std::vector<std::optional<Eigen::Vector2d>> TracePoints(
    const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
    const TraceCueConfig& config) {
  const size_t n = std::min(tcp_history.size(), static_cast<size_t>(std::max(config.length, 0)));
  std::vector<std::optional<Eigen::Vector2d>> out;
  out.reserve(n);
  for (size_t i = tcp_history.size() - n; i < tcp_history.size(); ++i) {
    out.push_back(camera.Project(tcp_history[i]));
  }
  return out;
}

namespace {

// DrawTrace of a validated config.
void Draw(const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
          const TraceCueConfig& config, core::Image* out) {
  AXB_CHECK(out != nullptr, "DrawTrace needs an output image");
  if (tcp_history.empty()) throw InputError("trace: needs at least the current TCP position");
  const int w = camera.intrinsics.width, h = camera.intrinsics.height;
  out->Resize(w, h);
  std::fill(out->data.begin(), out->data.end(), uint8_t{0});
  if (w == 0 || h == 0) return;
  const auto points = TracePoints(camera, tcp_history, config);
  cv::Mat image(h, w, CV_8UC3, out->data.data());
  const int n = static_cast<int>(points.size());
  // Brightness of point i (0 oldest): the newest of N is 1, the oldest possible min_brightness.
  auto colour = [&](int i) {
    const int age = n - 1 - i;
    const double b =
        config.length > 1 ? 1.0 - (1.0 - config.min_brightness) * age / (config.length - 1) : 1.0;
    return cv::Scalar(std::round(config.rgb[0] * b), std::round(config.rgb[1] * b),
                      std::round(config.rgb[2] * b));
  };
  // Oldest first, so newer segments lie on top.
  for (int i = 0; i < n; ++i) {
    if (!points[i]) continue;
    const bool joined = i > 0 && points[i - 1];
    draw::Line(image, joined ? *points[i - 1] : *points[i], *points[i], colour(i),
               config.thickness_px);
  }
}

}  // namespace

void DrawTrace(const core::Camera& camera, std::span<const Eigen::Vector3d> tcp_history,
               const TraceCueConfig& config, core::Image* out) {
  ValidateTraceCueConfig(config);
  Draw(camera, tcp_history, config, out);
}

const CueType& TraceCueType() {
  static const CueType row = [] {
    TypedCueType<TraceCueConfig> t;
    t.name = "trace";
    t.presets = {{"trace", TraceCueConfig{}}};
    fields::SetFieldFunctions(&t, Fields());
    t.format = [](const TraceCueConfig&) {
      return CueFormat{CueDtype::kUint8, 3, CueKind::kImage};
    };
    t.needs = [](const TraceCueConfig& c) { return CueNeeds{.history = c.length}; };
    t.compute = [](const TraceCueConfig& c, const CueInputs& in, CueOutput* out) {
      Draw(in.camera, in.tcp_history, c, &out->image);
    };
    return MakeCueType(std::move(t));
  }();
  return row;
}

}  // namespace axisbench::cue
