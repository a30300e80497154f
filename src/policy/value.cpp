#include "axisbench/policy/value.hpp"

#include <cstdio>
#include <cstring>

#include "axisbench/core/error.hpp"

namespace axisbench::policy {
namespace {

enum class Scalar { kBool, kU8, kI8, kU16, kI16, kU32, kI32, kU64, kI64, kF32, kF64 };

struct DTypeInfo {
  std::string_view name;
  Scalar scalar;
  size_t itemsize;
};

// Little-endian only: this is what numpy writes on every machine axisbench runs on.
constexpr DTypeInfo kDTypes[] = {
    {"|b1", Scalar::kBool, 1}, {"|u1", Scalar::kU8, 1},  {"|i1", Scalar::kI8, 1},
    {"<u2", Scalar::kU16, 2},  {"<i2", Scalar::kI16, 2}, {"<u4", Scalar::kU32, 4},
    {"<i4", Scalar::kI32, 4},  {"<u8", Scalar::kU64, 8}, {"<i8", Scalar::kI64, 8},
    {"<f4", Scalar::kF32, 4},  {"<f8", Scalar::kF64, 8},
};

const DTypeInfo* FindDType(std::string_view dtype) {
  for (const DTypeInfo& info : kDTypes) {
    if (info.name == dtype) return &info;
  }
  return nullptr;
}

std::string SupportedDTypes() {
  std::string out;
  for (const DTypeInfo& info : kDTypes) out += (out.empty() ? "" : " ") + std::string(info.name);
  return out;
}

const DTypeInfo& RequireDType(std::string_view dtype, std::string_view context) {
  const DTypeInfo* info = FindDType(dtype);
  if (info == nullptr) {
    throw InputError(std::string(context) + (context.empty() ? "" : ": ") + "unsupported dtype \"" +
                     std::string(dtype) + "\" (supported: " + SupportedDTypes() + ")");
  }
  return *info;
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename Out>
std::vector<Out> Convert(const NdArray& a) {
  a.Validate("ndarray");
  const DTypeInfo& info = *FindDType(a.dtype);
  const size_t n = static_cast<size_t>(a.element_count());
  std::vector<Out> out(n);
  const uint8_t* p = a.data.data();
  for (size_t i = 0; i < n; ++i, p += info.itemsize) {
    switch (info.scalar) {
      case Scalar::kBool:
        out[i] = static_cast<Out>(*p != 0);
        break;
      case Scalar::kU8:
        out[i] = static_cast<Out>(*p);
        break;
      case Scalar::kI8:
        out[i] = static_cast<Out>(Load<int8_t>(p));
        break;
      case Scalar::kU16:
        out[i] = static_cast<Out>(Load<uint16_t>(p));
        break;
      case Scalar::kI16:
        out[i] = static_cast<Out>(Load<int16_t>(p));
        break;
      case Scalar::kU32:
        out[i] = static_cast<Out>(Load<uint32_t>(p));
        break;
      case Scalar::kI32:
        out[i] = static_cast<Out>(Load<int32_t>(p));
        break;
      case Scalar::kU64:
        out[i] = static_cast<Out>(Load<uint64_t>(p));
        break;
      case Scalar::kI64:
        out[i] = static_cast<Out>(Load<int64_t>(p));
        break;
      case Scalar::kF32:
        out[i] = static_cast<Out>(Load<float>(p));
        break;
      case Scalar::kF64:
        out[i] = static_cast<Out>(Load<double>(p));
        break;
    }
  }
  return out;
}

template <typename T>
NdArray FromTyped(std::string dtype, std::vector<int64_t> shape, std::span<const T> data) {
  NdArray a{std::move(dtype), std::move(shape), {}};
  if (static_cast<int64_t>(data.size()) != a.element_count()) {
    throw InputError("ndarray " + a.dtype + " " + ShapeString(a.shape) + ": given " +
                     std::to_string(data.size()) + " elements, the shape needs " +
                     std::to_string(a.element_count()));
  }
  // One copy, no zero fill first (this runs for every image of every observation).
  const auto* bytes = reinterpret_cast<const uint8_t*>(data.data());
  a.data.assign(bytes, bytes + data.size_bytes());
  return a;
}

}  // namespace

std::string ShapeString(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

NdArray NdArray::FromUint8(std::vector<int64_t> shape, std::vector<uint8_t>&& data) {
  NdArray a{"|u1", std::move(shape), std::move(data)};
  a.Validate("ndarray");
  return a;
}

NdArray NdArray::FromUint8(std::vector<int64_t> shape, std::span<const uint8_t> data) {
  return FromTyped("|u1", std::move(shape), data);
}

NdArray NdArray::FromFloat32(std::vector<int64_t> shape, std::span<const float> data) {
  return FromTyped("<f4", std::move(shape), data);
}

NdArray NdArray::FromFloat64(std::vector<int64_t> shape, std::span<const double> data) {
  return FromTyped("<f8", std::move(shape), data);
}

NdArray NdArray::FromMatrix(const Eigen::MatrixXd& m, std::string_view dtype) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = m;
  std::vector<int64_t> shape = {m.rows(), m.cols()};
  const std::span<const double> values(row_major.data(), static_cast<size_t>(row_major.size()));
  if (dtype == "<f8") return FromFloat64(std::move(shape), values);
  if (dtype == "<f4") {
    const std::vector<float> f(values.begin(), values.end());
    return FromFloat32(std::move(shape), f);
  }
  throw InputError("NdArray::FromMatrix: dtype must be <f4 or <f8, got \"" + std::string(dtype) +
                   "\"");
}

int64_t NdArray::element_count() const {
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) throw InputError("ndarray: negative dimension in shape " + ShapeString(shape));
    n *= d;
  }
  return n;
}

size_t NdArray::itemsize() const { return RequireDType(dtype, "ndarray").itemsize; }

void ValidateNdArray(std::string_view dtype, const std::vector<int64_t>& shape, size_t data_bytes,
                     std::string_view context) {
  const DTypeInfo& info = RequireDType(dtype, context);
  const std::string where = std::string(context) + (context.empty() ? "" : ": ");
  // Overflow-safe: a forged shape must not wrap around to the data size.
  uint64_t needed = info.itemsize;
  bool overflow = false;
  for (int64_t d : shape) {
    if (d < 0) throw InputError(where + "negative dimension in shape " + ShapeString(shape));
  }
  for (int64_t d : shape) {
    if (d == 0) {
      needed = 0;
      overflow = false;
      break;
    }
    if (needed > UINT64_MAX / static_cast<uint64_t>(d)) overflow = true;
    needed *= static_cast<uint64_t>(d);
  }
  if (overflow || needed != data_bytes) {
    throw InputError(where + "data holds " + std::to_string(data_bytes) + " bytes, shape " +
                     ShapeString(shape) + " of " + std::string(dtype) + " needs " +
                     (overflow ? std::string("more than 2^64") : std::to_string(needed)));
  }
}

void NdArray::Validate(std::string_view context) const {
  ValidateNdArray(dtype, shape, data.size(), context);
}

std::vector<double> NdArray::AsFloat64() const { return Convert<double>(*this); }

std::vector<float> NdArray::AsFloat32() const { return Convert<float>(*this); }

std::span<const uint8_t> NdArray::AsUint8() const {
  if (dtype != "|u1") throw InputError("ndarray: expected dtype |u1, got " + dtype);
  Validate("ndarray");
  return data;
}

Eigen::MatrixXd NdArray::AsMatrix() const {
  const std::vector<double> v = AsFloat64();
  if (shape.size() == 1) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  if (shape.size() == 2) {
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        v.data(), shape[0], shape[1]);
  }
  throw InputError("ndarray: expected 1 or 2 dimensions for a matrix, got shape " +
                   ShapeString(shape));
}

std::string_view KindName(Value::Kind kind) {
  switch (kind) {
    case Value::Kind::kNil:
      return "nil";
    case Value::Kind::kBool:
      return "bool";
    case Value::Kind::kInt:
      return "integer";
    case Value::Kind::kFloat:
      return "float";
    case Value::Kind::kString:
      return "string";
    case Value::Kind::kBytes:
      return "bytes";
    case Value::Kind::kArray:
      return "array";
    case Value::Kind::kMap:
      return "map";
    case Value::Kind::kNdArray:
      return "ndarray";
  }
  return "?";
}

std::string Value::Describe() const {
  switch (kind()) {
    case Kind::kNil:
      return "nil";
    case Kind::kBool:
      return std::get<bool>(v_) ? "true" : "false";
    case Kind::kInt:
      return std::to_string(std::get<int64_t>(v_));
    case Kind::kFloat: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9g", std::get<double>(v_));
      return buf;
    }
    case Kind::kString: {
      const std::string& s = std::get<std::string>(v_);
      return "string \"" + (s.size() > 40 ? s.substr(0, 40) + "..." : s) + "\"";
    }
    case Kind::kBytes:
      return "bytes (" + std::to_string(std::get<Bytes>(v_).size()) + ")";
    case Kind::kArray:
      return "array (" + std::to_string(std::get<Array>(v_).size()) + ")";
    case Kind::kMap:
      return "map (" + std::to_string(std::get<Map>(v_).size()) + ")";
    case Kind::kNdArray: {
      const NdArray& a = std::get<NdArray>(v_);
      return "ndarray " + a.dtype + " " + ShapeString(a.shape);
    }
  }
  return "?";
}

namespace {
[[noreturn]] void Mismatch(std::string_view expected, const Value& v) {
  throw InputError("expected " + std::string(expected) + ", got " + v.Describe());
}
}  // namespace

bool Value::AsBool() const {
  if (kind() != Kind::kBool) Mismatch("a bool", *this);
  return std::get<bool>(v_);
}

int64_t Value::AsInt() const {
  if (kind() != Kind::kInt) Mismatch("an integer", *this);
  return std::get<int64_t>(v_);
}

double Value::AsDouble() const {
  if (kind() == Kind::kInt) return static_cast<double>(std::get<int64_t>(v_));
  if (kind() != Kind::kFloat) Mismatch("a number", *this);
  return std::get<double>(v_);
}

const std::string& Value::AsString() const {
  if (kind() != Kind::kString) Mismatch("a string", *this);
  return std::get<std::string>(v_);
}

const Bytes& Value::AsBytes() const {
  if (kind() != Kind::kBytes) Mismatch("bytes", *this);
  return std::get<Bytes>(v_);
}

const Array& Value::AsArray() const {
  if (kind() != Kind::kArray) Mismatch("an array", *this);
  return std::get<Array>(v_);
}

Array& Value::AsArray() {
  if (kind() != Kind::kArray) Mismatch("an array", *this);
  return std::get<Array>(v_);
}

const Map& Value::AsMap() const {
  if (kind() != Kind::kMap) Mismatch("a map", *this);
  return std::get<Map>(v_);
}

Map& Value::AsMap() {
  if (kind() != Kind::kMap) Mismatch("a map", *this);
  return std::get<Map>(v_);
}

const NdArray& Value::AsNdArray() const {
  if (kind() != Kind::kNdArray) Mismatch("an ndarray", *this);
  return std::get<NdArray>(v_);
}

}  // namespace axisbench::policy
