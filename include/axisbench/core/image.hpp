#pragma once
// The one image type of axisbench: 8-bit RGB, row-major H x W x 3, row 0 at the top, the
// layout of every image sent to a policy or stored in a dataset.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace axisbench::core {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;  // width * height * 3 bytes: R, G, B of (row 0, col 0), ...

  Image() = default;
  // A black image of the given size.
  Image(int w, int h) : width(w), height(h), data(static_cast<size_t>(w) * h * 3, 0) {}

  // Makes the image w x h, keeping the buffer (and its contents) when the size is unchanged.
  void Resize(int w, int h) {
    width = w;
    height = h;
    data.resize(static_cast<size_t>(w) * h * 3);
  }

  size_t Index(int x, int y) const { return (static_cast<size_t>(y) * width + x) * 3; }
  uint8_t* Pixel(int x, int y) { return data.data() + Index(x, y); }
  const uint8_t* Pixel(int x, int y) const { return data.data() + Index(x, y); }

  bool operator==(const Image&) const = default;
};

}  // namespace axisbench::core
