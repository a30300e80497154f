#pragma once
// The dynamic value of a policy message (observation, reply, metadata): what msgpack can
// carry plus numpy arrays. The wire form lives in codec.hpp; this header has no msgpack type.

#include <Eigen/Core>
#include <concepts>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace axisbench::policy {

// Raw bytes (msgpack bin).
using Bytes = std::vector<uint8_t>;

// An n-dimensional array as numpy holds it: C (row-major) order, little-endian elements.
// `dtype` is numpy's dtype string. Supported: "|b1", "|u1", "|i1", "<u2", "<i2", "<u4",
// "<i4", "<u8", "<i8", "<f4", "<f8". A 0-dimensional array (shape []) holds one element.
struct NdArray {
  std::string dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;  // exactly element_count() * itemsize() bytes when valid

  // Builders; `data` is in row-major order and must hold prod(shape) elements (throws
  // InputError otherwise). The uint8 overload taking a vector moves it in (no copy).
  static NdArray FromUint8(std::vector<int64_t> shape, std::vector<uint8_t>&& data);
  static NdArray FromUint8(std::vector<int64_t> shape, std::span<const uint8_t> data);
  static NdArray FromFloat32(std::vector<int64_t> shape, std::span<const float> data);
  static NdArray FromFloat64(std::vector<int64_t> shape, std::span<const double> data);
  // A matrix as a 2-D array of shape [rows, cols] in row-major order (numpy's layout, whatever
  // Eigen's storage order), stored as float32 ("<f4") or float64 ("<f8").
  static NdArray FromMatrix(const Eigen::MatrixXd& m, std::string_view dtype = "<f4");

  // prod(shape); 1 for shape []. Throws InputError for a negative dimension.
  int64_t element_count() const;
  // Bytes per element of `dtype`. Throws InputError naming the dtype if it is not supported.
  size_t itemsize() const;

  // Throws InputError "<context>: ..." unless the dtype is supported, no dimension is
  // negative and `data` holds exactly prod(shape) * itemsize bytes.
  void Validate(std::string_view context) const;

  // Elements converted to double (any supported dtype; bools give 0/1). Throws as Validate.
  std::vector<double> AsFloat64() const;
  // Elements as float (float32 exactly, other dtypes converted). Throws as Validate.
  std::vector<float> AsFloat32() const;
  // The bytes of a "|u1" array. Throws InputError for another dtype.
  std::span<const uint8_t> AsUint8() const;
  // A 1-D array as a column vector, a 2-D array as a matrix read in row-major order.
  // Throws InputError for other ranks.
  Eigen::MatrixXd AsMatrix() const;

  bool operator==(const NdArray&) const = default;
};

// Throws as NdArray::Validate for an array of `dtype` and `shape` whose data holds
// `data_bytes` bytes.
void ValidateNdArray(std::string_view dtype, const std::vector<int64_t>& shape, size_t data_bytes,
                     std::string_view context);

// Shape as text: "[2,3]", "[]".
std::string ShapeString(const std::vector<int64_t>& shape);

class Value;
using Array = std::vector<Value>;
// Map keys are strings (msgpack str or bin keys both decode to a string). Keys are ordered.
using Map = std::map<std::string, Value, std::less<>>;

// nil, bool, integer, float, string, bytes, array, map or ndarray.
class Value {
 public:
  enum class Kind { kNil, kBool, kInt, kFloat, kString, kBytes, kArray, kMap, kNdArray };

  Value() = default;  // nil
  Value(std::nullptr_t) {}
  Value(bool b) : v_(b) {}
  template <std::integral T>
  requires(!std::same_as<T, bool>) Value(T i) : v_(static_cast<int64_t>(i)) {}
  template <std::floating_point T>
  Value(T x) : v_(static_cast<double>(x)) {}
  Value(const char* s) : v_(std::string(s)) {}
  Value(std::string_view s) : v_(std::string(s)) {}
  Value(std::string s) : v_(std::move(s)) {}
  Value(Bytes b) : v_(std::move(b)) {}
  Value(Array a) : v_(std::move(a)) {}
  Value(Map m) : v_(std::move(m)) {}
  Value(NdArray a) : v_(std::move(a)) {}

  Kind kind() const { return static_cast<Kind>(v_.index()); }
  bool is_nil() const { return kind() == Kind::kNil; }
  bool is_map() const { return kind() == Kind::kMap; }
  bool is_array() const { return kind() == Kind::kArray; }
  bool is_ndarray() const { return kind() == Kind::kNdArray; }

  // Typed access. Each throws InputError "expected <kind>, got <Describe()>" on a mismatch.
  bool AsBool() const;
  int64_t AsInt() const;
  double AsDouble() const;  // a float, or an integer converted
  const std::string& AsString() const;
  const Bytes& AsBytes() const;
  const Array& AsArray() const;
  Array& AsArray();
  const Map& AsMap() const;
  Map& AsMap();
  const NdArray& AsNdArray() const;

  // Short description for messages: "nil", "true", "42", "string \"abc\"", "bytes (12)",
  // "array (3)", "map (2)", "ndarray <f4 [2,3]".
  std::string Describe() const;

  bool operator==(const Value&) const = default;

 private:
  std::variant<std::monostate, bool, int64_t, double, std::string, Bytes, Array, Map, NdArray> v_;
};

// Name of a kind for messages: "nil", "bool", "integer", "float", "string", "bytes", "array",
// "map", "ndarray".
std::string_view KindName(Value::Kind kind);

}  // namespace axisbench::policy
