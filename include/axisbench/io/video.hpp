#pragma once
// MP4 rollout videos (OpenCV's FFmpeg backend: H.264, which browsers play, or MPEG-4 part 2
// where FFmpeg lacks an H.264 encoder), written to a temporary name and moved into place only
// when closed, so a crash never leaves a truncated video. H.264 needs even frame sizes.

#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "axisbench/core/image.hpp"

namespace axisbench::io {

class VideoWriter {
 public:
  // Frames must all have the size of the first one. Throws Error if the file cannot be opened.
  VideoWriter(std::filesystem::path path, double fps);
  ~VideoWriter();  // without Close(): the temporary file is removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void Add(const core::Image& frame);
  // Finishes the file and renames it to the final path.
  void Close();
  int frames() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_, tmp_;
  double fps_;
  int frames_ = 0;
};

// The images side by side, left to right (all of one height), into `out` (buffer reused).
void TileHorizontally(std::span<const core::Image* const> images, core::Image* out);

// Writes `text` in white on a dark strip across the top of `image` (kCaptionHeight pixels).
inline constexpr int kCaptionHeight = 18;  // px
void DrawCaption(core::Image* image, const std::string& text);

}  // namespace axisbench::io
