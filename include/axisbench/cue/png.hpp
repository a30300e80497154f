#pragma once
// PNG files of core::Image (RGB, row 0 at the top), e.g. sample renders and cues.

#include <filesystem>

#include "axisbench/core/image.hpp"

namespace axisbench::cue {

// Writes `image` as an 8-bit RGB PNG. Throws Error naming the path if it cannot be written,
// InternalError if the image's buffer does not match its size.
void WritePng(const core::Image& image, const std::filesystem::path& path);

// Reads a PNG (or any format OpenCV decodes) as RGB. Throws InputError naming the path if the
// file is missing or cannot be decoded.
core::Image ReadPng(const std::filesystem::path& path);

}  // namespace axisbench::cue
