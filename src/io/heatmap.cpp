#include "axisbench/io/heatmap.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "axisbench/core/error.hpp"

namespace axisbench::io {
namespace {

constexpr int kMargin = 70, kTop = 60, kBarWidth = 24, kBarGap = 30, kBarLabels = 60;
const cv::Scalar kInk(30, 30, 30);  // BGR

// Success: red (0) -> yellow (0.5) -> green (1). Difference: blue (-1) -> white -> red (+1).
cv::Scalar Colour(double v, bool difference) {
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  if (difference) {
    v = std::clamp(v, -1.0, 1.0);
    if (v < 0) return cv::Scalar(255, lerp(255, 90, -v), lerp(255, 40, -v));
    return cv::Scalar(lerp(255, 40, v), lerp(255, 60, v), 255);
  }
  v = std::clamp(v, 0.0, 1.0);
  if (v < 0.5) return cv::Scalar(50, lerp(60, 210, 2 * v), lerp(210, 230, 2 * v));
  return cv::Scalar(lerp(50, 80, 2 * v - 1), lerp(210, 180, 2 * v - 1), lerp(230, 60, 2 * v - 1));
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, bool centred = false,
          cv::Scalar colour = kInk) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (centred) at -= cv::Point(size.width / 2, -size.height / 2);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

void WriteHeatmap(const HeatmapSpec& spec, const std::filesystem::path& png) {
  if (spec.cells.empty()) throw InputError("heatmap " + png.string() + ": no cells");
  Eigen::Vector2d lo = spec.base_xy, hi = spec.base_xy;
  for (const auto& c : spec.cells) {
    lo = lo.cwiseMin(c.min);
    hi = hi.cwiseMax(c.max);
  }
  for (const auto& r : spec.regions) {
    lo = lo.cwiseMin(r.min);
    hi = hi.cwiseMax(r.max);
  }
  lo -= Eigen::Vector2d::Constant(0.05);
  hi += Eigen::Vector2d::Constant(0.05);
  const double ppm = spec.pixels_per_metre;
  const int plot_w = static_cast<int>(std::ceil((hi.y() - lo.y()) * ppm));
  const int plot_h = static_cast<int>(std::ceil((hi.x() - lo.x()) * ppm));
  cv::Mat img(kTop + plot_h + kMargin, kMargin + plot_w + kBarGap + kBarWidth + kBarLabels, CV_8UC3,
              cv::Scalar(255, 255, 255));
  // World (x, y) -> pixel: +x up, +y left.
  auto px = [&](double x, double y) {
    return cv::Point(kMargin + static_cast<int>(std::lround((hi.y() - y) * ppm)),
                     kTop + static_cast<int>(std::lround((hi.x() - x) * ppm)));
  };
  cv::rectangle(img, px(hi.x(), hi.y()), px(lo.x(), lo.y()), cv::Scalar(235, 235, 235), cv::FILLED);
  for (const auto& c : spec.cells) {
    const cv::Point a = px(c.max.x(), c.max.y()), b = px(c.min.x(), c.min.y());
    cv::rectangle(img, a, b, c.n > 0 ? Colour(c.value, spec.difference) : cv::Scalar(190, 190, 190),
                  cv::FILLED);
    cv::rectangle(img, a, b, cv::Scalar(255, 255, 255), 1);
    if (c.n > 0) {
      char buf[32];
      std::snprintf(buf, sizeof buf, spec.difference ? "%+.2f" : "%.2f", c.value);
      const double scale = std::clamp(std::min(b.x - a.x, b.y - a.y) / 110.0, 0.3, 0.7);
      Text(img, buf, (a + b) / 2, scale, true);
    }
  }
  for (const auto& r : spec.regions) {
    cv::rectangle(img, px(r.max.x(), r.max.y()), px(r.min.x(), r.min.y()), kInk, 2);
  }
  const cv::Point base = px(spec.base_xy.x(), spec.base_xy.y());
  cv::circle(img, base, 9, kInk, cv::FILLED);
  Text(img, "robot base", base + cv::Point(12, 5), 0.45);
  // Axes: ticks every 0.1 m.
  const cv::Point corner = px(lo.x(), hi.y());
  cv::line(img, corner, px(lo.x(), lo.y()), kInk, 1);
  cv::line(img, corner, px(hi.x(), hi.y()), kInk, 1);
  for (double y = std::ceil(lo.y() * 10) / 10; y <= hi.y() + 1e-9; y += 0.1) {
    const cv::Point p = px(lo.x(), y);
    cv::line(img, p, p + cv::Point(0, 5), kInk, 1);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", std::abs(y) < 1e-9 ? 0.0 : y);
    Text(img, buf, p + cv::Point(0, 18), 0.4, true);
  }
  for (double x = std::ceil(lo.x() * 10) / 10; x <= hi.x() + 1e-9; x += 0.1) {
    const cv::Point p = px(x, hi.y());
    cv::line(img, p, p - cv::Point(5, 0), kInk, 1);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", std::abs(x) < 1e-9 ? 0.0 : x);
    Text(img, buf, p - cv::Point(36, -4), 0.4);
  }
  Text(img, "y (m), robot's left <", cv::Point(kMargin + plot_w / 2, kTop + plot_h + 45), 0.5, true);
  Text(img, "x (m)", cv::Point(8, kTop - 10), 0.5);
  // The title shrinks to fit the image width.
  double title_scale = 0.55;
  int baseline = 0;
  while (title_scale > 0.3 &&
         cv::getTextSize(spec.title, cv::FONT_HERSHEY_SIMPLEX, title_scale, 1, &baseline).width >
             img.cols - 20) {
    title_scale -= 0.05;
  }
  Text(img, spec.title, cv::Point(10, 30), title_scale);
  // Colour bar.
  const int bx = kMargin + plot_w + kBarGap;
  const double v0 = spec.difference ? -1.0 : 0.0;
  for (int row = 0; row < plot_h; ++row) {
    const double v = 1.0 - (1.0 - v0) * row / std::max(plot_h - 1, 1);
    cv::line(img, cv::Point(bx, kTop + row), cv::Point(bx + kBarWidth, kTop + row),
             Colour(v, spec.difference), 1);
  }
  cv::rectangle(img, cv::Point(bx, kTop), cv::Point(bx + kBarWidth, kTop + plot_h), kInk, 1);
  for (double v : spec.difference ? std::vector<double>{1, 0.5, 0, -0.5, -1}
                                  : std::vector<double>{1, 0.75, 0.5, 0.25, 0}) {
    const int row = kTop + static_cast<int>(std::lround((1.0 - v) / (1.0 - v0) * (plot_h - 1)));
    char buf[16];
    std::snprintf(buf, sizeof buf, spec.difference ? "%+.1f" : "%.2f", v);
    Text(img, buf, cv::Point(bx + kBarWidth + 5, row + 4), 0.4);
  }
  const auto tmp = png.string() + ".tmp.png";
  if (!cv::imwrite(tmp, img)) throw Error(png.string() + ": cannot write");
  std::filesystem::rename(tmp, png);
}

}  // namespace axisbench::io
