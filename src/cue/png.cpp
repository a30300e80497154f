#include "axisbench/cue/png.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {

void WritePng(const core::Image& image, const std::filesystem::path& path) {
  AXB_CHECK(image.data.size() == static_cast<size_t>(image.width) * image.height * 3 &&
                image.width > 0 && image.height > 0,
            "WritePng: image buffer does not match its size");
  // OpenCV stores BGR; the header wraps our buffer without copying it.
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), bgr);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw Error(path.string() + ": cannot write PNG");
}

core::Image ReadPng(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": image file not found");
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(path.string() + ": cannot decode image");
  core::Image image(bgr.cols, bgr.rows);
  cv::Mat rgb(image.height, image.width, CV_8UC3, image.data.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image;
}

}  // namespace axisbench::cue
