#include "axisbench/policy/codec.hpp"

#include <cstring>
#include <limits>
#include <msgpack.hpp>
#include <optional>
#include <string>

#include "axisbench/core/error.hpp"

namespace axisbench::policy {
namespace {

constexpr std::string_view kNdArrayKey = "__ndarray__";
constexpr std::string_view kNpGenericKey = "__npgeneric__";

// The key path of the value being encoded or decoded, for messages: "a.b[3]".
class KeyPath {
 public:
  explicit KeyPath(std::string_view context) : context_(context) {}

  void PushKey(std::string_view key) {
    marks_.push_back(path_.size());
    if (!path_.empty()) path_ += '.';
    path_ += key;
  }
  void PushIndex(size_t i) {
    marks_.push_back(path_.size());
    path_ += '[';
    path_ += std::to_string(i);
    path_ += ']';
  }
  void Pop() {
    path_.resize(marks_.back());
    marks_.pop_back();
  }
  // "context: path" (or "context" at the top level).
  std::string Where() const { return std::string(context_) + (path_.empty() ? "" : ": " + path_); }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(Where() + ": " + what); }

 private:
  std::string_view context_;
  std::string path_;
  std::vector<size_t> marks_;
};

// ---------------------------------------------------------------------------------- encoding

using Packer = msgpack::packer<msgpack::sbuffer>;

void PackStr(Packer& pk, std::string_view s) {
  pk.pack_str(static_cast<uint32_t>(s.size()));
  pk.pack_str_body(s.data(), static_cast<uint32_t>(s.size()));
}

void PackBinKey(Packer& pk, std::string_view s) {
  pk.pack_bin(static_cast<uint32_t>(s.size()));
  pk.pack_bin_body(s.data(), static_cast<uint32_t>(s.size()));
}

// A float64 (0xcb and the big-endian IEEE bits), whatever its value. msgpack-c's pack_double
// writes an integral double as an integer instead (2.0 as 2; 1.8e19 as a uint64 beyond what
// Decode accepts back), so a float would not stay a float on the wire (the fuzzer found it).
void PackFloat64(Packer& pk, double d) {
  uint64_t bits = 0;
  std::memcpy(&bits, &d, sizeof bits);
  char buf[9];
  buf[0] = static_cast<char>(0xcb);
  for (int i = 0; i < 8; ++i) buf[1 + i] = static_cast<char>(bits >> (56 - 8 * i));
  pk.pack_bin_body(buf, sizeof buf);  // appends the bytes as they are
}

void PackValue(Packer& pk, const Value& v, KeyPath& path);

void PackMap(Packer& pk, const Map& m, KeyPath& path) {
  pk.pack_map(static_cast<uint32_t>(m.size()));
  for (const auto& [key, value] : m) {
    PackStr(pk, key);
    path.PushKey(key);
    PackValue(pk, value, path);
    path.Pop();
  }
}

void PackNdArray(Packer& pk, const NdArray& a, KeyPath& path) {
  a.Validate(path.Where());
  // Same entry order as numpy's packer, so both sides produce identical bytes.
  pk.pack_map(4);
  PackBinKey(pk, kNdArrayKey);
  pk.pack_true();
  PackBinKey(pk, "data");
  pk.pack_bin(static_cast<uint32_t>(a.data.size()));
  pk.pack_bin_body(reinterpret_cast<const char*>(a.data.data()),
                   static_cast<uint32_t>(a.data.size()));
  PackBinKey(pk, "dtype");
  PackStr(pk, a.dtype);
  PackBinKey(pk, "shape");
  pk.pack_array(static_cast<uint32_t>(a.shape.size()));
  for (int64_t d : a.shape) pk.pack_int64(d);
}

void PackValue(Packer& pk, const Value& v, KeyPath& path) {
  switch (v.kind()) {
    case Value::Kind::kNil:
      pk.pack_nil();
      return;
    case Value::Kind::kBool:
      v.AsBool() ? pk.pack_true() : pk.pack_false();
      return;
    case Value::Kind::kInt:
      pk.pack_int64(v.AsInt());
      return;
    case Value::Kind::kFloat:
      PackFloat64(pk, v.AsDouble());
      return;
    case Value::Kind::kString:
      PackStr(pk, v.AsString());
      return;
    case Value::Kind::kBytes: {
      const Bytes& b = v.AsBytes();
      pk.pack_bin(static_cast<uint32_t>(b.size()));
      pk.pack_bin_body(reinterpret_cast<const char*>(b.data()), static_cast<uint32_t>(b.size()));
      return;
    }
    case Value::Kind::kArray: {
      const Array& a = v.AsArray();
      pk.pack_array(static_cast<uint32_t>(a.size()));
      for (size_t i = 0; i < a.size(); ++i) {
        path.PushIndex(i);
        PackValue(pk, a[i], path);
        path.Pop();
      }
      return;
    }
    case Value::Kind::kMap:
      PackMap(pk, v.AsMap(), path);
      return;
    case Value::Kind::kNdArray:
      PackNdArray(pk, v.AsNdArray(), path);
      return;
  }
  AXB_CHECK(false, "unhandled value kind");
}

// ---------------------------------------------------------------------------------- decoding

std::string_view TypeName(msgpack::type::object_type t) {
  switch (t) {
    case msgpack::type::NIL:
      return "nil";
    case msgpack::type::BOOLEAN:
      return "bool";
    case msgpack::type::POSITIVE_INTEGER:
    case msgpack::type::NEGATIVE_INTEGER:
      return "integer";
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return "float";
    case msgpack::type::STR:
      return "str";
    case msgpack::type::BIN:
      return "bin";
    case msgpack::type::ARRAY:
      return "array";
    case msgpack::type::MAP:
      return "map";
    case msgpack::type::EXT:
      return "ext";
  }
  return "unknown";
}

// A str or bin object as a string view, or nullopt for any other type.
std::optional<std::string_view> StrOrBin(const msgpack::object& o) {
  if (o.type == msgpack::type::STR) return std::string_view(o.via.str.ptr, o.via.str.size);
  if (o.type == msgpack::type::BIN) return std::string_view(o.via.bin.ptr, o.via.bin.size);
  return std::nullopt;
}

const msgpack::object* FindKey(const msgpack::object_map& m, std::string_view key) {
  for (uint32_t i = 0; i < m.size; ++i) {
    if (StrOrBin(m.ptr[i].key) == key) return &m.ptr[i].val;
  }
  return nullptr;
}

Value ToValue(const msgpack::object& o, KeyPath& path);

NdArray ToNdArray(const msgpack::object_map& m, KeyPath& path) {
  const msgpack::object* data = FindKey(m, "data");
  const msgpack::object* dtype = FindKey(m, "dtype");
  const msgpack::object* shape = FindKey(m, "shape");
  if (data == nullptr) path.Fail("ndarray without a \"data\" entry");
  if (dtype == nullptr) path.Fail("ndarray without a \"dtype\" entry");
  if (shape == nullptr) path.Fail("ndarray without a \"shape\" entry");
  if (data->type != msgpack::type::BIN) {
    path.Fail("ndarray \"data\" must be bin, got " + std::string(TypeName(data->type)));
  }
  const std::optional<std::string_view> dtype_str = StrOrBin(*dtype);
  if (!dtype_str) {
    path.Fail("ndarray \"dtype\" must be a string, got " + std::string(TypeName(dtype->type)));
  }
  if (shape->type != msgpack::type::ARRAY) {
    path.Fail("ndarray \"shape\" must be an array, got " + std::string(TypeName(shape->type)));
  }
  NdArray a;
  a.dtype = std::string(*dtype_str);
  a.shape.reserve(shape->via.array.size);
  for (uint32_t i = 0; i < shape->via.array.size; ++i) {
    const msgpack::object& d = shape->via.array.ptr[i];
    if (d.type != msgpack::type::POSITIVE_INTEGER ||
        d.via.u64 > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      path.Fail("ndarray \"shape\" must hold non-negative integers, got " +
                std::string(TypeName(d.type)) + " at index " + std::to_string(i));
    }
    a.shape.push_back(static_cast<int64_t>(d.via.u64));
  }
  // Checked before the copy, so a bad header never costs one.
  ValidateNdArray(a.dtype, a.shape, data->via.bin.size, path.Where());
  const auto* bytes = reinterpret_cast<const uint8_t*>(data->via.bin.ptr);
  a.data.assign(bytes, bytes + data->via.bin.size);
  return a;
}

Value ToValue(const msgpack::object& o, KeyPath& path) {
  switch (o.type) {
    case msgpack::type::NIL:
      return Value();
    case msgpack::type::BOOLEAN:
      return Value(o.via.boolean);
    case msgpack::type::POSITIVE_INTEGER:
      if (o.via.u64 > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        path.Fail("integer " + std::to_string(o.via.u64) + " out of range (int64)");
      }
      return Value(static_cast<int64_t>(o.via.u64));
    case msgpack::type::NEGATIVE_INTEGER:
      return Value(o.via.i64);
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return Value(o.via.f64);
    case msgpack::type::STR:
      return Value(std::string(o.via.str.ptr, o.via.str.size));
    case msgpack::type::BIN: {
      const auto* p = reinterpret_cast<const uint8_t*>(o.via.bin.ptr);
      return Value(Bytes(p, p + o.via.bin.size));
    }
    case msgpack::type::ARRAY: {
      Array a;
      a.reserve(o.via.array.size);
      for (uint32_t i = 0; i < o.via.array.size; ++i) {
        path.PushIndex(i);
        a.push_back(ToValue(o.via.array.ptr[i], path));
        path.Pop();
      }
      return Value(std::move(a));
    }
    case msgpack::type::MAP: {
      const msgpack::object_map& m = o.via.map;
      if (FindKey(m, kNdArrayKey) != nullptr) return Value(ToNdArray(m, path));
      if (FindKey(m, kNpGenericKey) != nullptr) {
        const msgpack::object* data = FindKey(m, "data");
        if (data == nullptr) path.Fail("numpy scalar without a \"data\" entry");
        return ToValue(*data, path);
      }
      Map out;
      for (uint32_t i = 0; i < m.size; ++i) {
        const std::optional<std::string_view> key = StrOrBin(m.ptr[i].key);
        if (!key) {
          path.Fail("map key of type " + std::string(TypeName(m.ptr[i].key.type)) +
                    " (keys must be str or bin)");
        }
        path.PushKey(*key);
        Value value = ToValue(m.ptr[i].val, path);
        if (!out.emplace(std::string(*key), std::move(value)).second) {
          path.Fail("duplicate key");
        }
        path.Pop();
      }
      return Value(std::move(out));
    }
    case msgpack::type::EXT:
      path.Fail("msgpack ext type " + std::to_string(o.via.ext.type()) + " is not supported");
  }
  path.Fail("unknown msgpack type " + std::to_string(static_cast<int>(o.type)));
}

// Walks the frame's msgpack structure without allocating and checks that it is one complete
// object: every str/bin/ext length lies inside the frame, and at every container header the
// objects still owed (this container's and every open one's) fit in the bytes left, since each
// takes at least one byte. msgpack-c allocates a container's storage when it reads the header,
// so without this a frame of S bytes could declare nested containers of S elements each and
// make it allocate (depth x S x 24) bytes before noticing they are not there.
void CheckStructure(std::span<const uint8_t> bytes, const KeyPath& path) {
  const size_t size = bytes.size();
  size_t pos = 0;
  uint64_t owed = 1;  // objects still to read: the root
  const auto truncated = [&] {
    path.Fail("truncated message (" + std::to_string(size) + " bytes)");
  };
  // The big-endian unsigned integer of `n` bytes at pos.
  const auto uint_at = [&](size_t n) -> uint64_t {
    if (size - pos < n) truncated();
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) v = (v << 8) | bytes[pos + i];
    pos += n;
    return v;
  };
  const auto skip = [&](uint64_t n) {
    if (size - pos < n) truncated();
    pos += static_cast<size_t>(n);
  };
  size_t at = 0;  // where the current object starts
  // A container of `declared` entries, each `per_entry` objects, starts at `at`.
  const auto open = [&](uint64_t declared, const char* what, uint64_t per_entry) {
    owed += per_entry * declared;
    if (owed > size - pos) {
      path.Fail("malformed msgpack: a declared size exceeds the message: " + std::string(what) +
                " of " + std::to_string(declared) + " at byte " + std::to_string(at) + " needs " +
                std::to_string(owed) + " more objects, " + std::to_string(size - pos) +
                " bytes are left");
    }
  };
  while (owed > 0) {
    if (pos >= size) truncated();
    at = pos;
    const uint8_t b = bytes[pos++];
    --owed;
    if (b <= 0x7f || b >= 0xe0 || b == 0xc0 || b == 0xc2 || b == 0xc3) continue;  // in the byte
    if ((b & 0xf0) == 0x80) {
      open(b & 0x0fu, "map", 2);
    } else if ((b & 0xf0) == 0x90) {
      open(b & 0x0fu, "array", 1);
    } else if ((b & 0xe0) == 0xa0) {
      skip(b & 0x1fu);
    } else {
      switch (b) {
        case 0xc4:  // bin8
        case 0xd9:  // str8
          skip(uint_at(1));
          break;
        case 0xc5:  // bin16
        case 0xda:  // str16
          skip(uint_at(2));
          break;
        case 0xc6:  // bin32
        case 0xdb:  // str32
          skip(uint_at(4));
          break;
        case 0xc7:  // ext8, ext16, ext32: length, type, data
          skip(uint_at(1) + 1);
          break;
        case 0xc8:
          skip(uint_at(2) + 1);
          break;
        case 0xc9:
          skip(uint_at(4) + 1);
          break;
        case 0xcc:  // uint8
        case 0xd0:  // int8
          skip(1);
          break;
        case 0xcd:  // uint16
        case 0xd1:  // int16
          skip(2);
          break;
        case 0xca:  // float32
        case 0xce:  // uint32
        case 0xd2:  // int32
          skip(4);
          break;
        case 0xcb:  // float64
        case 0xcf:  // uint64
        case 0xd3:  // int64
          skip(8);
          break;
        case 0xd4:  // fixext1, 2, 4, 8, 16: type, data
          skip(2);
          break;
        case 0xd5:
          skip(3);
          break;
        case 0xd6:
          skip(5);
          break;
        case 0xd7:
          skip(9);
          break;
        case 0xd8:
          skip(17);
          break;
        case 0xdc:  // array16, array32
          open(uint_at(2), "array", 1);
          break;
        case 0xdd:
          open(uint_at(4), "array", 1);
          break;
        case 0xde:  // map16, map32: a key and a value per entry
          open(uint_at(2), "map", 2);
          break;
        case 0xdf:
          open(uint_at(4), "map", 2);
          break;
        default:  // 0xc1, never used
          path.Fail("malformed msgpack: byte 0xc1 at offset " + std::to_string(at) +
                    " is not a msgpack type");
      }
    }
  }
  if (pos != size) path.Fail(std::to_string(size - pos) + " trailing bytes after the message");
}

// Strings and bins stay in the caller's buffer while the object tree is converted.
bool ReferenceAll(msgpack::type::object_type, size_t, void*) { return true; }

}  // namespace

struct Encoder::Impl {
  msgpack::sbuffer buffer{size_t{1} << 20};
};

Encoder::Encoder() : impl_(std::make_unique<Impl>()) {}
Encoder::~Encoder() = default;
Encoder::Encoder(Encoder&&) noexcept = default;
Encoder& Encoder::operator=(Encoder&&) noexcept = default;

std::span<const uint8_t> Encoder::Encode(const Value& message, std::string_view context) {
  impl_->buffer.clear();  // keeps its capacity
  Packer pk(impl_->buffer);
  KeyPath path(context);
  PackValue(pk, message, path);
  return {reinterpret_cast<const uint8_t*>(impl_->buffer.data()), impl_->buffer.size()};
}

std::span<const uint8_t> Encoder::Encode(const Map& message, std::string_view context) {
  impl_->buffer.clear();
  Packer pk(impl_->buffer);
  KeyPath path(context);
  PackMap(pk, message, path);
  return {reinterpret_cast<const uint8_t*>(impl_->buffer.data()), impl_->buffer.size()};
}

std::vector<uint8_t> Encode(const Value& message, std::string_view context) {
  Encoder encoder;
  const std::span<const uint8_t> bytes = encoder.Encode(message, context);
  return {bytes.begin(), bytes.end()};
}

Value Decode(std::span<const uint8_t> bytes, std::string_view context, const DecodeLimits& limits) {
  KeyPath path(context);
  if (bytes.size() > limits.max_message_bytes) {
    path.Fail("message of " + std::to_string(bytes.size()) + " bytes exceeds the maximum of " +
              std::to_string(limits.max_message_bytes) + " bytes");
  }
  if (bytes.empty()) path.Fail("empty message");
  CheckStructure(bytes, path);  // before msgpack allocates anything a header declares
  // Belt and braces: the same bound once more, and the depth limit.
  const msgpack::unpack_limit limit(bytes.size(), bytes.size(), bytes.size(), bytes.size(),
                                    bytes.size(), static_cast<size_t>(limits.max_depth));
  size_t offset = 0;
  msgpack::object_handle handle;
  try {
    handle = msgpack::unpack(reinterpret_cast<const char*>(bytes.data()), bytes.size(), offset,
                             &ReferenceAll, nullptr, limit);
  } catch (const msgpack::insufficient_bytes&) {
    path.Fail("truncated message (" + std::to_string(bytes.size()) + " bytes)");
  } catch (const msgpack::depth_size_overflow&) {
    path.Fail("nested deeper than " + std::to_string(limits.max_depth) + " levels");
  } catch (const msgpack::size_overflow& e) {
    path.Fail(std::string("malformed msgpack: a declared size exceeds the message: ") + e.what());
  } catch (const msgpack::unpack_error& e) {
    path.Fail(std::string("malformed msgpack: ") + e.what());
  }
  if (offset != bytes.size()) {
    path.Fail(std::to_string(bytes.size() - offset) + " trailing bytes after the message");
  }
  return ToValue(handle.get(), path);
}

}  // namespace axisbench::policy
