#include "common/errors.hpp"
#include "axisbench/policy/value.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "axisbench/core/error.hpp"
#include "common/matchers.hpp"

// Suites are named policy* so that `ctest -R policy` selects this layer's tests.
namespace axisbench::policy {
namespace {

using axisbench::testing::MessageOf;

TEST(PolicyValue, BuildersHoldRowMajorData) {
  const std::vector<float> f = {1.5f, -2.0f, 3.25f, 0.0f, 1e-3f, 7.0f};
  const NdArray a = NdArray::FromFloat32({2, 3}, f);
  EXPECT_EQ(a.dtype, "<f4");
  EXPECT_EQ(a.data.size(), 24u);
  EXPECT_EQ(a.AsFloat32(), f);
  EXPECT_EQ(a.AsFloat64()[2], 3.25);
  EXPECT_EQ(a.AsMatrix()(0, 2), 3.25);  // row 0, column 2 in numpy's order
  EXPECT_EQ(a.AsMatrix()(1, 0), 0.0);

  std::vector<uint8_t> pixels(4 * 5 * 3, 7);
  const uint8_t* before = pixels.data();
  const NdArray img = NdArray::FromUint8({4, 5, 3}, std::move(pixels));
  EXPECT_EQ(img.data.data(), before) << "the vector overload must move, not copy";
  EXPECT_EQ(img.AsUint8().size(), 60u);
}

TEST(PolicyValue, MatrixIsWrittenRowMajorWhateverEigensOrder) {
  Eigen::Matrix3d K;
  K << 100, 0, 64, 0, 110, 48, 0, 0, 1;
  const NdArray a = NdArray::FromMatrix(K, "<f8");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3, 3}));
  const std::vector<double> v = a.AsFloat64();
  EXPECT_EQ(v[2], 64.0);  // K(0,2), the third element in row-major order
  EXPECT_EQ(v[5], 48.0);
  EXPECT_TRUE(axisbench::testing::EigenNear(a.AsMatrix(), K, 0.0));
  EXPECT_TRUE(axisbench::testing::EigenNear(NdArray::FromMatrix(K).AsMatrix(), K, 1e-5));
}

TEST(PolicyValue, ValidateNamesSizeShapeAndDtype) {
  NdArray a{"<f4", {2, 3}, std::vector<uint8_t>(100)};
  EXPECT_EQ(MessageOf([&] { a.Validate("policy reply: observation/image"); }),
            "policy reply: observation/image: data holds 100 bytes, shape [2,3] of <f4 needs 24");
  a.dtype = ">f4";
  EXPECT_NE(MessageOf([&] { a.Validate("x"); }).find("x: unsupported dtype \">f4\""),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              NdArray::FromFloat32({2, 2}, std::vector<float>(3));
            }).find("given 3 elements, the shape needs 4"),
            std::string::npos);
  const NdArray empty{"<f8", {0, 7}, {}};
  EXPECT_NO_THROW(empty.Validate("x"));
  const NdArray scalar{"<i8", {}, std::vector<uint8_t>(8)};
  EXPECT_EQ(scalar.element_count(), 1);
  EXPECT_NO_THROW(scalar.Validate("x"));
  // A forged shape must not wrap around to the data size.
  const NdArray huge{"<f8", {int64_t{1} << 62, 4}, {}};
  EXPECT_NE(MessageOf([&] { huge.Validate("x"); }).find("needs more than 2^64"),
            std::string::npos);
}

TEST(PolicyValue, ConvertsEveryIntegerDtype) {
  const NdArray i4{"<i4", {2}, {0xff, 0xff, 0xff, 0xff, 5, 0, 0, 0}};
  EXPECT_EQ(i4.AsFloat64(), (std::vector<double>{-1.0, 5.0}));
  const NdArray b1{"|b1", {3}, {1, 0, 1}};
  EXPECT_EQ(b1.AsFloat64(), (std::vector<double>{1.0, 0.0, 1.0}));
  EXPECT_NE(MessageOf([&] { b1.AsUint8(); }).find("expected dtype |u1, got |b1"),
            std::string::npos);
}

TEST(PolicyValue, TypedAccessNamesWhatItGot) {
  const Value s = "hello";
  EXPECT_EQ(s.AsString(), "hello");
  EXPECT_EQ(MessageOf([&] { s.AsMap(); }), "expected a map, got string \"hello\"");
  EXPECT_EQ(Value(3).AsDouble(), 3.0);
  EXPECT_EQ(Value(int64_t{-4}).AsInt(), -4);
  EXPECT_EQ(Value(2.5f).kind(), Value::Kind::kFloat);
  EXPECT_EQ(Value(true).kind(), Value::Kind::kBool);
  EXPECT_EQ(Value(NdArray::FromFloat64({2}, std::vector<double>{1, 2})).Describe(),
            "ndarray <f8 [2]");
  EXPECT_EQ(Value(Map{{"a", 1}}).Describe(), "map (1)");
}

}  // namespace
}  // namespace axisbench::policy
