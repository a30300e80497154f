#pragma once
// Messages shared by the codec tests (codec_helper.py checks the same values).

#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "axisbench/policy/value.hpp"

namespace axisbench::policy::test {

template <typename T>
inline std::vector<T> Ramp(size_t n, double scale) {
  std::vector<T> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<T>(static_cast<double>(i) * scale - 3.0);
  return v;
}

// Arrays of 1 to 4 dimensions in each of uint8, float32 and float64.
inline Map ArrayMessage() {
  Map m;
  const std::vector<std::vector<int64_t>> shapes = {{5}, {3, 4}, {2, 3, 4}, {2, 2, 3, 3}};
  for (size_t k = 0; k < shapes.size(); ++k) {
    const auto& shape = shapes[k];
    const size_t n = static_cast<size_t>(
        std::accumulate(shape.begin(), shape.end(), int64_t{1}, std::multiplies<>()));
    std::vector<uint8_t> u8(n);
    for (size_t i = 0; i < n; ++i) u8[i] = static_cast<uint8_t>(i * 37 + k);
    const std::string d = std::to_string(shape.size()) + "d";
    m["u8_" + d] = NdArray::FromUint8(shape, std::move(u8));
    m["f4_" + d] = NdArray::FromFloat32(shape, Ramp<float>(n, 0.37));
    m["f8_" + d] = NdArray::FromFloat64(shape, Ramp<double>(n, 1.0 / 3.0));
  }
  return m;
}

inline Map MixedMessage() {
  Map m;
  m["prompt"] = "pick up the bowl";
  m["long_string"] = std::string(300, 'x');
  m["empty"] = "";
  m["nil"] = nullptr;
  m["yes"] = true;
  m["no"] = false;
  m["ints"] = Array{0,
                    1,
                    -1,
                    127,
                    128,
                    -33,
                    255,
                    65536,
                    -70000,
                    int64_t{1} << 40,
                    std::numeric_limits<int64_t>::min()};
  m["floats"] = Array{0.5, -1e300, 1.0 / 3.0};
  m["bytes"] = Bytes{0, 1, 2, 255};
  m["nested"] = Map{{"inner", Map{{"deep", Array{Map{{"k", 1}}, "s"}}}},
                    {"arr", NdArray::FromFloat32({1}, std::vector<float>{2.5f})}};
  return m;
}

}  // namespace axisbench::policy::test
