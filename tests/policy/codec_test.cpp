#include "common/errors.hpp"
#include "axisbench/policy/codec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numeric>

#include "axisbench/core/error.hpp"
#include "axisbench/policy/bench.hpp"
#include "policy/test_messages.hpp"

namespace axisbench::policy {
namespace {

using axisbench::testing::MessageOf;

using test::ArrayMessage;
using test::MixedMessage;

TEST(PolicyCodec, ArraysRoundTripExactly) {
  const Map m = ArrayMessage();
  const Value back = Decode(Encode(m));
  EXPECT_EQ(back, Value(m));
  EXPECT_EQ(back.AsMap().at("f4_3d").AsNdArray().shape, (std::vector<int64_t>{2, 3, 4}));
}

TEST(PolicyCodec, StringsScalarsAndNestedMapsRoundTrip) {
  const Map m = MixedMessage();
  EXPECT_EQ(Decode(Encode(m)), Value(m));
}

TEST(PolicyCodec, NdArrayIsAMapWithBinKeysAsNumpyWrites) {
  const NdArray a = NdArray::FromFloat32({2}, std::vector<float>{1.0f, 2.0f});
  const std::vector<uint8_t> bytes = Encode(Value(a));
  // fixmap(4), then bin8 of length 11 "__ndarray__", true.
  ASSERT_GE(bytes.size(), 15u);
  EXPECT_EQ(bytes[0], 0x84);
  EXPECT_EQ(bytes[1], 0xc4);
  EXPECT_EQ(bytes[2], 11);
  EXPECT_EQ(std::string(bytes.begin() + 3, bytes.begin() + 14), "__ndarray__");
  EXPECT_EQ(bytes[14], 0xc3);
}

TEST(PolicyCodec, AcceptsStrKeysAndNumpyScalars) {
  // {"a": {"__ndarray__": true, "data": bin(2), "dtype": "|u1", "shape": [2]},
  //  "s": {b"__npgeneric__": true, b"data": 1.5, b"dtype": "<f8"}}
  const std::vector<uint8_t> bytes = {
      0x82, 0xa1, 'a',  0x84, 0xab, '_', '_',  'n',  'd', 'a',  'r',  'r',  'a',  'y', '_',
      '_',  0xc3, 0xa4, 'd',  'a',  't', 'a',  0xc4, 2,   9,    8,    0xa5, 'd',  't', 'y',
      'p',  'e',  0xa3, '|',  'u',  '1', 0xa5, 's',  'h', 'a',  'p',  'e',  0x91, 2,   0xa1,
      's',  0x83, 0xc4, 13,   '_',  '_', 'n',  'p',  'g', 'e',  'n',  'e',  'r',  'i', 'c',
      '_',  '_',  0xc3, 0xc4, 4,    'd', 'a',  't',  'a', 0xcb, 0x3f, 0xf8, 0,    0,   0,
      0,    0,    0,    0xc4, 5,    'd', 't',  'y',  'p', 'e',  0xa3, '<',  'f',  '8'};
  const Value v = Decode(bytes);
  EXPECT_EQ(v.AsMap().at("a").AsNdArray(), (NdArray{"|u1", {2}, {9, 8}}));
  EXPECT_EQ(v.AsMap().at("s").AsDouble(), 1.5);
}

// An encoded {"observation/image": <f4 [2,3]} whose data we can corrupt.
std::vector<uint8_t> SmallArrayMessage() {
  return Encode(Map{{"observation/image", NdArray::FromFloat32({2, 3}, std::vector<float>(6))}});
}

TEST(PolicyCodec, RefusesTruncatedInput) {
  std::vector<uint8_t> bytes = SmallArrayMessage();
  bytes.resize(bytes.size() - 5);
  EXPECT_EQ(MessageOf([&] { Decode(bytes, "policy reply"); }),
            "policy reply: truncated message (" + std::to_string(bytes.size()) + " bytes)");
  EXPECT_EQ(MessageOf([&] { Decode({}, "policy reply"); }), "policy reply: empty message");
}

TEST(PolicyCodec, RefusesTrailingBytes) {
  std::vector<uint8_t> bytes = SmallArrayMessage();
  bytes.push_back(0xc0);
  EXPECT_EQ(MessageOf([&] { Decode(bytes, "policy reply"); }),
            "policy reply: 1 trailing bytes after the message");
}

TEST(PolicyCodec, RefusesDataShapeMismatch) {
  // 100 bytes of data under shape [2,3] of <f4.
  const NdArray bad{"<f4", {2, 3}, std::vector<uint8_t>(100)};
  // The same array forged as a plain map (str keys, which the decoder accepts too).
  const Value forged = Map{
      {"observation/image",
       Map{{"__ndarray__", true}, {"data", Bytes(100)}, {"dtype", "<f4"}, {"shape", Array{2, 3}}}}};
  EXPECT_EQ(MessageOf([&] { Decode(Encode(forged), "policy reply"); }),
            "policy reply: observation/image: data holds 100 bytes, shape [2,3] of <f4 needs 24");
  EXPECT_EQ(MessageOf([&] {
              Encode(Map{{"observation/state", bad}}, "policy request");
            }),
            "policy request: observation/state: data holds 100 bytes, shape [2,3] of <f4 needs 24");
}

TEST(PolicyCodec, RefusesUnknownDtype) {
  const Value forged =
      Map{{"actions",
           Map{{"__ndarray__", true}, {"data", Bytes(16)}, {"dtype", "<c8"}, {"shape", Array{2}}}}};
  const std::string msg = MessageOf([&] { Decode(Encode(forged), "policy reply"); });
  EXPECT_EQ(msg.rfind("policy reply: actions: unsupported dtype \"<c8\" (supported: |b1", 0), 0u)
      << msg;
}

TEST(PolicyCodec, RefusesMalformedNdArrays) {
  const auto decode = [](Map array) {
    array["__ndarray__"] = true;
    return MessageOf([&] { Decode(Encode(Map{{"x", array}}), "m"); });
  };
  EXPECT_EQ(decode({{"dtype", "<f4"}, {"shape", Array{}}}),
            "m: x: ndarray without a \"data\" entry");
  EXPECT_EQ(decode({{"data", "abcd"}, {"dtype", "<f4"}, {"shape", Array{}}}),
            "m: x: ndarray \"data\" must be bin, got str");
  EXPECT_EQ(decode({{"data", Bytes(4)}, {"dtype", "<f4"}, {"shape", Array{-1}}}),
            "m: x: ndarray \"shape\" must hold non-negative integers, got integer at index 0");
}

TEST(PolicyCodec, RefusesOversizeMessages) {
  const std::vector<uint8_t> bytes = SmallArrayMessage();
  DecodeLimits limits;
  limits.max_message_bytes = 10;
  EXPECT_EQ(MessageOf([&] { Decode(bytes, "policy reply", limits); }),
            "policy reply: message of " + std::to_string(bytes.size()) +
                " bytes exceeds the maximum of 10 bytes");
}

TEST(PolicyCodec, RefusesForgedSizesDeepNestingAndOddKeys) {
  // array32 header declaring 2^32-1 elements, followed by nothing.
  const std::vector<uint8_t> forged = {0xdd, 0xff, 0xff, 0xff, 0xff, 0x01};
  EXPECT_NE(MessageOf([&] { Decode(forged, "m"); }).find("m: malformed msgpack"),
            std::string::npos);
  Value deep = 1;
  for (int i = 0; i < 40; ++i) deep = Array{deep};
  DecodeLimits limits;
  limits.max_depth = 32;
  EXPECT_EQ(MessageOf([&] { Decode(Encode(deep), "m", limits); }),
            "m: nested deeper than 32 levels");
  const std::vector<uint8_t> int_key = {0x81, 0x01, 0x02};  // {1: 2}
  EXPECT_EQ(MessageOf([&] { Decode(int_key, "m"); }),
            "m: map key of type integer (keys must be str or bin)");
  const std::vector<uint8_t> big = {0xcf, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff};
  EXPECT_EQ(MessageOf([&] { Decode(big, "m"); }),
            "m: integer 18446744073709551615 out of range (int64)");
}

TEST(PolicyCodec, IntegralFloatsStayFloats) {
  // msgpack-c packs an integral double as an integer; the codec writes float64 (as Python's
  // msgpack does), so 2.0 decodes as a float and 1.8e19 (beyond int64) decodes at all.
  for (const double x : {2.0, -3.0, 0.0, 1.8e19, -1e300}) {
    const std::vector<uint8_t> bytes = Encode(Value(x));
    ASSERT_EQ(bytes.size(), 9u) << x;
    EXPECT_EQ(bytes[0], 0xcb) << x;
    const Value back = Decode(bytes);
    EXPECT_EQ(back.kind(), Value::Kind::kFloat) << x;
    EXPECT_EQ(back.AsDouble(), x);
  }
}

TEST(PolicyCodec, RefusesNestedForgedCountsAtTheHeader) {
  // Three array32 headers, each declaring 60000 elements, padded with nils to 64 KiB: each
  // count alone fits the frame, together they cannot. The decoder must refuse at the second
  // header (byte 5), before msgpack allocates storage for the declared elements; a decoder that
  // only bounds each count by the frame size allocates 3 x 60000 elements and then reports the
  // frame as truncated.
  std::vector<uint8_t> frame;
  for (int i = 0; i < 3; ++i) frame.insert(frame.end(), {0xdd, 0x00, 0x00, 0xea, 0x60});
  frame.resize(65536, 0xc0);
  EXPECT_EQ(MessageOf([&] { Decode(frame, "m"); }),
            "m: malformed msgpack: a declared size exceeds the message: array of 60000 at byte 5 "
            "needs 119999 more objects, 65526 bytes are left");
  // A bin whose declared length runs past the frame is truncation, found before any copy.
  const std::vector<uint8_t> bin = {0xc6, 0x7f, 0xff, 0xff, 0xff, 0x00};
  EXPECT_EQ(MessageOf([&] { Decode(bin, "m"); }), "m: truncated message (6 bytes)");
  const std::vector<uint8_t> never_used = {0x91, 0xc1};
  EXPECT_EQ(MessageOf([&] { Decode(never_used, "m"); }),
            "m: malformed msgpack: byte 0xc1 at offset 1 is not a msgpack type");
}

}  // namespace
}  // namespace axisbench::policy
