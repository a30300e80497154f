#pragma once
// Drawing helpers shared by the image cues (private to the cue library): sub-pixel, 8-connected
// OpenCV lines (no anti-aliasing, so every machine draws the same bytes), clipped first so
// that OpenCV's fixed-point coordinates cannot overflow for points far outside the image.

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace axisbench::cue::draw {

inline constexpr int kShift = 4;     // fractional bits of the end points handed to OpenCV
inline constexpr int kLineType = 8;  // cv::LINE_8

// p in OpenCV's fixed-point pixel coordinates.
cv::Point Fixed(const Eigen::Vector2d& p);

// Clips segment a-b to the rectangle [lo, hi] (Liang–Barsky). False if nothing is left.
bool ClipSegment(Eigen::Vector2d& a, Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi);

// Draws segment a-b (clipped to the image grown by `thickness` + 2 pixels) in `colour`.
void Line(cv::Mat& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
          const cv::Scalar& colour, int thickness);

}  // namespace axisbench::cue::draw
