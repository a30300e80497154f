// The C++ codec against the Python one (scripts/serve_policy.py's msgpack-numpy helpers, the
// same form openpi uses): bytes go C++ -> Python -> C++ and must come back exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "axisbench/core/error.hpp"
#include "axisbench/policy/codec.hpp"
#include "policy/test_messages.hpp"

namespace axisbench::policy {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Everything codec_helper.py checks: test::ArrayMessage() and test::MixedMessage().
Map FullRequest() {
  Map request = test::ArrayMessage();
  for (auto& [key, value] : test::MixedMessage()) request[key] = value;
  return request;
}

class PolicyCodecPython : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("axisbench_codec_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `request`, runs codec_helper.py on it; returns its exit status.
  int RunHelper(const std::vector<uint8_t>& request) {
    std::ofstream(dir_ / "request.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(request.data()),
               static_cast<std::streamsize>(request.size()));
    const fs::path helper = fs::path(AXISBENCH_TEST_DATA_DIR) / "policy" / "codec_helper.py";
    const std::string cmd = "/usr/bin/python3 '" + helper.string() + "' '" +
                            (dir_ / "request.bin").string() + "' '" + dir_.string() + "'";
    return std::system(cmd.c_str());
  }

  fs::path dir_;
};

TEST_F(PolicyCodecPython, PythonDecodesOurBytesAndReencodesThemIdentically) {
  const Map request = FullRequest();
  const std::vector<uint8_t> bytes = Encode(request);
  ASSERT_EQ(RunHelper(bytes), 0) << "codec_helper.py failed (see its message above)";
  const std::vector<uint8_t> echo = ReadBytes(dir_ / "echo.bin");
  EXPECT_EQ(echo, bytes) << "Python's encoding of the decoded message differs from ours";
  EXPECT_EQ(Decode(echo), Value(request));
}

TEST_F(PolicyCodecPython, WeDecodePythonsArraysScalarsAndNesting) {
  ASSERT_EQ(RunHelper(Encode(FullRequest())), 0);
  const Map made = Decode(ReadBytes(dir_ / "made.bin"), "python message").AsMap();

  std::vector<double> f8(6);
  for (int i = 0; i < 6; ++i) f8[i] = i / 7.0;
  EXPECT_EQ(made.at("f8_matrix").AsNdArray(), NdArray::FromFloat64({2, 3}, f8));
  EXPECT_EQ(made.at("f4_vector").AsNdArray(),
            NdArray::FromFloat32({3}, std::vector<float>{0.1f, -2.5f, 1e-7f}));
  std::vector<uint8_t> pixels(4 * 5 * 3);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i % 251);
  EXPECT_EQ(made.at("u8_image").AsNdArray(), NdArray::FromUint8({4, 5, 3}, std::move(pixels)));
  const NdArray& i4 = made.at("i4").AsNdArray();
  EXPECT_EQ(i4.dtype, "<i4");
  EXPECT_EQ(i4.AsFloat64(), (std::vector<double>{-1, 2, 2147483647}));
  const NdArray& i8 = made.at("i8").AsNdArray();
  EXPECT_EQ(i8.dtype, "<i8");
  EXPECT_EQ(i8.shape, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(i8.AsFloat64(), (std::vector<double>{-std::ldexp(1.0, 40), 3}));
  EXPECT_EQ(made.at("b1").AsNdArray(), (NdArray{"|b1", {3}, {1, 0, 1}}));
  EXPECT_EQ(made.at("zero_d").AsNdArray().shape, std::vector<int64_t>{});
  EXPECT_EQ(made.at("zero_d").AsNdArray().AsFloat64(), std::vector<double>{3.5});
  EXPECT_EQ(made.at("empty").AsNdArray(), (NdArray{"<f4", {0, 7}, {}}));
  EXPECT_EQ(made.at("scalar_f4"), Value(0.25));
  EXPECT_EQ(made.at("scalar_i8"), Value(-7));
  EXPECT_EQ(made.at("text"), Value("h\xc3\xa9llo"));
  EXPECT_EQ(made.at("nested"),
            Value(Map{{"list", Array{1, "two", 3.5, nullptr, true}}, {"bytes", Bytes{0, 255}}}));
}

TEST_F(PolicyCodecPython, BinKeyedArrayWithWrongSizeIsRefused) {
  ASSERT_EQ(RunHelper(Encode(FullRequest())), 0);
  try {
    Decode(ReadBytes(dir_ / "forged.bin"), "policy reply");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "policy reply: bad: data holds 100 bytes, shape [2,3] of <f4 needs 24");
  }
}

}  // namespace
}  // namespace axisbench::policy
