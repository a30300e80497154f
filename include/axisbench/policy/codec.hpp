#pragma once
// msgpack-numpy codec of policy messages, the wire form of openpi's policy servers.
//
// A Value encodes as msgpack (maps with str keys, floats as float64, integers in their smallest
// form, strings as str, Bytes as bin). An NdArray encodes as a map of four entries whose keys
// are msgpack *bin*: b"__ndarray__" -> true, b"data" -> bin of the raw bytes, b"dtype" -> str,
// b"shape" -> array of integers (what openpi's msgpack_numpy writes and tests for).
//
// Decoding accepts that form with bin or str keys, and numpy scalars
// ({b"__npgeneric__": true, b"data": value, b"dtype": str}, decoded to the plain value).
// Map keys must be str or bin; both decode to a string.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "axisbench/policy/value.hpp"

namespace axisbench::policy {

struct DecodeLimits {
  // Largest message accepted, in bytes (the openpi server imposes none; four 256x256 RGB
  // images take 0.8 MB).
  size_t max_message_bytes = size_t{64} << 20;
  // Deepest nesting of arrays and maps accepted.
  int max_depth = 32;
};

// Encodes into a buffer it keeps between calls, so that repeated encodes of same-sized
// observations allocate nothing; array data is copied once, straight into that buffer.
class Encoder {
 public:
  Encoder();
  ~Encoder();
  Encoder(Encoder&&) noexcept;
  Encoder& operator=(Encoder&&) noexcept;

  // The encoding of `message`, valid until the next Encode() or the encoder's destruction.
  // Throws InputError "<context>: <key path>: ..." for an NdArray that fails Validate().
  std::span<const uint8_t> Encode(const Value& message, std::string_view context = "message");
  // The same for a map, without wrapping (and so copying) it in a Value.
  std::span<const uint8_t> Encode(const Map& message, std::string_view context = "message");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot encoding (allocates a fresh buffer).
std::vector<uint8_t> Encode(const Value& message, std::string_view context = "message");

// Decodes exactly one msgpack object filling `bytes`. Throws InputError whose message starts
// with `context` and names the key path and what is wrong: truncated input, trailing bytes,
// a message larger than limits.max_message_bytes, nesting deeper than limits.max_depth, a map
// key that is not a string, an unsupported type (ext), an integer beyond int64, an ndarray
// with a missing entry, an unsupported dtype or data that does not hold prod(shape) * itemsize
// bytes, e.g. "policy reply: actions: data holds 100 bytes, shape [2,3] of <f4 needs 24".
Value Decode(std::span<const uint8_t> bytes, std::string_view context = "message",
             const DecodeLimits& limits = {});

}  // namespace axisbench::policy
