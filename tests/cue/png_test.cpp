#include "axisbench/cue/png.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {
namespace {

TEST(PngTest, RoundTripKeepsRgbOrderAndRows) {
  core::Image image(5, 3);
  image.Pixel(0, 0)[0] = 255;  // top-left red
  image.Pixel(4, 2)[2] = 200;  // bottom-right blue
  image.Pixel(2, 1)[1] = 17;
  const auto path = std::filesystem::temp_directory_path() / "axisbench_png_test.png";
  WritePng(image, path);
  std::ifstream f(path, std::ios::binary);
  char magic[4] = {};
  f.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_TRUE(ReadPng(path) == image);
  std::filesystem::remove(path);
}

TEST(PngTest, ErrorsNameThePath) {
  const core::Image image(2, 2);
  try {
    WritePng(image, "/nonexistent_dir/axisbench/out.png");
    ADD_FAILURE() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/axisbench/out.png"), std::string::npos);
  }
  try {
    ReadPng("/nonexistent_dir/in.png");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/in.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace axisbench::cue
