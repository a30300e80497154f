#include "axisbench/io/video.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstring>

#include "axisbench/core/error.hpp"

namespace axisbench::io {

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  cv::Mat bgr;
  int width = 0, height = 0;
};

VideoWriter::VideoWriter(std::filesystem::path path, double fps)
    : impl_(std::make_unique<Impl>()), path_(std::move(path)), fps_(fps) {
  tmp_ = path_.parent_path() / (path_.stem().string() + ".partial.mp4");
}

VideoWriter::~VideoWriter() {
  if (impl_ && impl_->writer.isOpened()) {
    impl_->writer.release();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void VideoWriter::Add(const core::Image& frame) {
  if (!impl_->writer.isOpened()) {
    if (frames_ > 0) throw InternalError("VideoWriter::Add after Close");
    impl_->width = frame.width;
    impl_->height = frame.height;
    // H.264 first: browsers play it (report.html embeds the videos); MPEG-4 part 2 they do
    // not, so it is only the fallback where FFmpeg has no H.264 encoder.
    const cv::Size size(frame.width, frame.height);
    if (!impl_->writer.open(tmp_.string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps_, size) &&
        !impl_->writer.open(tmp_.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, size)) {
      throw Error(path_.string() + ": cannot open an MP4 writer (OpenCV videoio with FFmpeg)");
    }
  }
  if (frame.width != impl_->width || frame.height != impl_->height) {
    throw InternalError("VideoWriter: frame size changed");
  }
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.data.data()));
  cv::cvtColor(rgb, impl_->bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(impl_->bgr);
  ++frames_;
}

void VideoWriter::Close() {
  if (!impl_->writer.isOpened()) throw Error(path_.string() + ": no frames to write");
  impl_->writer.release();
  std::filesystem::rename(tmp_, path_);
}

void TileHorizontally(std::span<const core::Image* const> images, core::Image* out) {
  int width = 0;
  const int height = images.empty() ? 0 : images.front()->height;
  for (const auto* im : images) {
    if (im->height != height) throw InternalError("TileHorizontally: heights differ");
    width += im->width;
  }
  out->Resize(width, height);
  for (int y = 0; y < height; ++y) {
    uint8_t* row = out->Pixel(0, y);
    for (const auto* im : images) {
      std::memcpy(row, im->Pixel(0, y), static_cast<size_t>(im->width) * 3);
      row += static_cast<size_t>(im->width) * 3;
    }
  }
}

void DrawCaption(core::Image* image, const std::string& text) {
  if (image->height < kCaptionHeight || image->width == 0) return;
  cv::Mat m(image->height, image->width, CV_8UC3, image->Pixel(0, 0));
  cv::rectangle(m, cv::Rect(0, 0, image->width, kCaptionHeight), cv::Scalar(24, 24, 24), cv::FILLED);
  cv::putText(m, text, cv::Point(6, kCaptionHeight - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace axisbench::io
