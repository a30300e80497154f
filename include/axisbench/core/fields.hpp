#pragma once
// One field list per config struct (after Drake's Serialize(Archive*) with named fields): a
// struct's fields are described once -- JSON key, member, range or rule, unit/doc string --
// and from that one list derive
//   - reading JSON (FieldList::Read): unknown keys named with the allowed ones, missing
//     required keys, wrong types and out-of-range values named with the key path and value;
//   - checking a struct built in code (FieldList::Validate), with the same messages;
//   - writing JSON (FieldList::Write) in the layout Read reads, every applicable field written.
// Defaults come from the struct's own member initialisers: Read starts from a value-initialised
// T (or the object it is given) and overwrites what the JSON holds.
//
// Messages (all InputError), as core::JsonPath words them:
//   "<source>: <path>.<key>: unknown key (allowed: a, b, c)"
//   "<source>: <path>.<key>: required key is missing"
//   "<source>: <path>.<key>: expected a number, got \"heavy\""      (integer, true or false,
//                                                                   a string, an array of 3
//                                                                   numbers)
//   "<source>: <path>.<key>: value -0.5 out of range [0, 10]"       ("(0, 10]" for open ends)
//   "<source>: <path>.<key>: must not be empty"                     (kNonEmpty strings)
//   "<source>: <path>.<key>: expected \"eef\" or \"center\", got \"x\""  (Choice)
// Validate words them the same with its `where` in place of the source.
//
// Example:
//   struct Gripper { double width = 0.08; int steps = 8; std::string link = "tcp"; };
//   const core::FieldList<Gripper>& GripperFields() {
//     static const core::FieldList<Gripper> list =
//         core::FieldList<Gripper>()
//             .Number("width", &Gripper::width, core::Range::Closed(0, 0.2), "m, between the pads")
//             .Int("steps", &Gripper::steps, 1, 1000, "control steps")
//             .String("link", &Gripper::link, core::kNonEmpty, "URDF link");
//     return list;
//   }
//   Gripper g = GripperFields().Read(core::JsonPath(json, "gripper.json"));
//   GripperFields().Validate(g, "gripper");
//   core::Json j = GripperFields().Write(g);
//
// A list refers to the lists of its nested structs (Struct, Inline, Group, Array) by address:
// keep every list in a function-local static, as above, so that it outlives its users.
// Custom fields take read/write functions that use core::Json: a source calling Custom needs
// <nlohmann/json.hpp>. The rest of this header needs only json_fwd.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "axisbench/core/json.hpp"

namespace axisbench::core {

class FieldListBase;

// A range of numbers: inclusive at each end unless that end is open.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;

  static Range Closed(double min, double max) { return {min, max, false, false}; }
  // (0, max]: positive, at most max.
  static Range Positive(double max) { return {0.0, max, true, false}; }
  static Range Any() { return {}; }

  bool Contains(double v) const;
  std::string ToString() const;  // "[0, 10]", "(0, 100]"
};

// Whether a string field may be empty.
enum StringRule { kAnyString, kNonEmpty };

// Where a struct is being read or checked, for a check's messages: Fail(key, what) throws
// InputError "<where>: <path>.<key>: <what>" (the path of the struct in its document, then the
// key; `key` may be "size[0]" or "regions[2].name").
class FieldScope {
 public:
  // `json` is the object being read, or null when a struct built in code is validated.
  FieldScope(std::string where, std::string path, const JsonPath* json = nullptr);
  explicit FieldScope(const JsonPath& json);

  [[noreturn]] void Fail(std::string_view key, const std::string& what) const;
  [[noreturn]] void Fail(const std::string& what) const;  // at the struct itself

  // Whether the JSON being read holds `key` (always false when validating).
  bool Given(std::string_view key) const;
  const JsonPath* json() const { return json_; }  // null when validating
  const std::string& where() const { return where_; }
  const std::string& path() const { return path_; }

  // The scope of a member (no JSON attached).
  FieldScope Child(std::string_view key) const;
  FieldScope Child(size_t index) const;

 private:
  std::string where_;
  std::string path_;
  const JsonPath* json_;
};

// One row of a list, type-erased; FieldList<T> builds them. Members are reached through
// `member` (the object -> the member's address; the identity for Group and whole-struct
// Custom rows).
struct FieldRow {
  enum class Kind {
    kNumber,          // double
    kOptionalNumber,  // std::optional<double>: written only when set
    kInt,             // int
    kBool,            // bool
    kString,          // std::string
    kNumbers,         // std::vector<double>
    kFixed,           // `size` doubles (or floats) in a row: Eigen::Vector2d/3d/4d, Vector4f
    kChoice,          // an enum by name
    kStruct,          // a nested field-listed struct, JSON object under `key`
    kInline,          // a nested field-listed struct whose keys sit in this object
    kArray,           // std::vector of a field-listed struct, JSON array of objects
    kCustom,          // read/write/check functions
    kCheck,           // not a field: a check of the whole struct (`check`), in list order
    kAfterRead,       // not a field: a hook run while reading (`read`), in list order
  };
  Kind kind = Kind::kNumber;
  std::string key;  // empty for kInline
  std::string doc;  // unit and meaning, for readers of the list
  std::function<void*(void*)> member;
  bool required = false;
  std::function<bool(const void*)> applies;       // the object -> whether the field applies
  Range range;                                    // kNumber, kOptionalNumber, kNumbers, kFixed
  int int_min = 0, int_max = 0;                   // kInt
  StringRule string_rule = kAnyString;            // kString
  int size = 0;                                   // kFixed: element count
  bool is_float = false;                          // kFixed: float elements
  size_t min_size = 0;                            // kNumbers: least element count
  std::vector<std::string> choices;               // kChoice: the names, by index
  std::function<size_t(const void*)> choice_get;  // member -> index (npos: unnamed)
  std::function<void(void*, size_t)> choice_set;  // member, index
  const FieldListBase* sub = nullptr;             // kStruct, kInline, kArray
  std::function<size_t(const void*)> array_size;  // kArray: member -> element count
  std::function<void(void*)> array_clear;         // kArray
  std::function<void*(void*)> array_append;       // kArray: appends T{}, returns it
  std::function<const void*(const void*, size_t)> array_at;   // kArray
  std::function<void(const JsonPath&, void*)> read;           // kCustom: json, member
  std::function<Json(const void*)> write;                     // kCustom: member -> json
  std::function<void(const void*, const FieldScope&)> check;  // kCustom (optional)
  bool whole_struct = false;  // kCustom on the whole struct: checks at the struct's scope
};

// The type-erased engine of FieldList<T> (fields.cpp); use FieldList<T>.
class FieldListBase {
 public:
  // The JSON keys of this object in list order (an Inline list's keys in its place), then
  // the keys added by AllowKey.
  std::vector<std::string> Keys() const;
  const std::vector<FieldRow>& rows() const { return rows_; }

  // The erased operations (FieldList<T> calls them with a T*).
  void ReadObject(const JsonPath& json, void* object, bool check_keys) const;
  void WriteObject(const void* object, Json& out) const;
  void ValidateObject(const void* object, const FieldScope& scope) const;
  Json WriteJson(const void* object) const;  // a new object, WriteObject into it

 protected:
  static FieldRow Row(FieldRow::Kind kind, std::string key, std::string doc,
                      std::function<void*(void*)> member);
  FieldRow& Add(FieldRow row);
  FieldRow& Last();

  std::vector<FieldRow> rows_;
  std::vector<std::string> extra_keys_;
  std::vector<std::function<void(const JsonPath&)>> before_read_;
};

template <typename T>
class FieldList : public FieldListBase {
 public:
  // --- fields -----------------------------------------------------------------------------
  FieldList& Number(std::string key, double T::*m, Range range, std::string doc = "") {
    return Simple(FieldRow::Kind::kNumber, std::move(key), Access(m), std::move(doc), range);
  }
  // Written only when set; reading a number sets it.
  FieldList& Number(std::string key, std::optional<double> T::*m, Range range,
                    std::string doc = "") {
    return Simple(FieldRow::Kind::kOptionalNumber, std::move(key), Access(m), std::move(doc),
                  range);
  }
  FieldList& Int(std::string key, int T::*m, int min, int max, std::string doc = "") {
    FieldRow& r = Add(Row(FieldRow::Kind::kInt, std::move(key), std::move(doc), Access(m)));
    r.int_min = min;
    r.int_max = max;
    return *this;
  }
  FieldList& Bool(std::string key, bool T::*m, std::string doc = "") {
    return Simple(FieldRow::Kind::kBool, std::move(key), Access(m), std::move(doc), {});
  }
  FieldList& String(std::string key, std::string T::*m, StringRule rule, std::string doc = "") {
    Simple(FieldRow::Kind::kString, std::move(key), Access(m), std::move(doc), {});
    Last().string_rule = rule;
    return *this;
  }
  // An array of numbers each in `range`, at least `min_size` of them.
  FieldList& Numbers(std::string key, std::vector<double> T::*m, Range range, size_t min_size = 0,
                     std::string doc = "") {
    Simple(FieldRow::Kind::kNumbers, std::move(key), Access(m), std::move(doc), range);
    Last().min_size = min_size;
    return *this;
  }
  // Fixed-size vectors: a JSON array of exactly that many numbers, each in `range`.
  FieldList& Vector(std::string key, Eigen::Vector2d T::*m, Range range, std::string doc = "") {
    return Fixed(std::move(key), Access(m), 2, false, range, std::move(doc));
  }
  FieldList& Vector(std::string key, Eigen::Vector3d T::*m, Range range, std::string doc = "") {
    return Fixed(std::move(key), Access(m), 3, false, range, std::move(doc));
  }
  FieldList& Vector(std::string key, Eigen::Vector4d T::*m, Range range, std::string doc = "") {
    return Fixed(std::move(key), Access(m), 4, false, range, std::move(doc));
  }
  FieldList& Vector(std::string key, Eigen::Vector4f T::*m, Range range, std::string doc = "") {
    return Fixed(std::move(key), Access(m), 4, true, range, std::move(doc));
  }
  // An enum by name: `choices` pairs each value with its JSON string.
  template <typename E>
  FieldList& Choice(std::string key, E T::*m, std::vector<std::pair<E, std::string>> choices,
                    std::string doc = "") {
    FieldRow& r = Add(Row(FieldRow::Kind::kChoice, std::move(key), std::move(doc), Access(m)));
    for (const auto& c : choices) r.choices.push_back(c.second);
    r.choice_get = [choices](const void* p) -> size_t {
      for (size_t i = 0; i < choices.size(); ++i) {
        if (choices[i].first == *static_cast<const E*>(p)) return i;
      }
      return static_cast<size_t>(-1);
    };
    r.choice_set = [choices](void* p, size_t i) { *static_cast<E*>(p) = choices[i].first; };
    return *this;
  }
  // A nested struct as a JSON object under `key`.
  template <typename S>
  FieldList& Struct(std::string key, S T::*m, const FieldList<S>& list, std::string doc = "") {
    FieldRow& r = Add(Row(FieldRow::Kind::kStruct, std::move(key), std::move(doc), Access(m)));
    r.sub = &list;
    return *this;
  }
  // A nested struct whose keys sit in this object (a struct of a lower layer, say).
  template <typename S>
  FieldList& Inline(S T::*m, const FieldList<S>& list) {
    FieldRow& r = Add(Row(FieldRow::Kind::kInline, "", "", Access(m)));
    r.sub = &list;
    return *this;
  }
  // A JSON object under `key` whose keys are fields of this same struct.
  FieldList& Group(std::string key, const FieldList<T>& list, std::string doc = "") {
    FieldRow& r = Add(
        Row(FieldRow::Kind::kStruct, std::move(key), std::move(doc), [](void* o) { return o; }));
    r.sub = &list;
    return *this;
  }
  // A std::vector of field-listed structs as a JSON array of objects; reading replaces the
  // member's elements.
  template <typename S>
  FieldList& Array(std::string key, std::vector<S> T::*m, const FieldList<S>& list,
                   std::string doc = "") {
    FieldRow& r = Add(Row(FieldRow::Kind::kArray, std::move(key), std::move(doc), Access(m)));
    r.sub = &list;
    r.array_size = [](const void* v) { return static_cast<const std::vector<S>*>(v)->size(); };
    r.array_clear = [](void* v) { static_cast<std::vector<S>*>(v)->clear(); };
    r.array_append = [](void* v) -> void* {
      return &static_cast<std::vector<S>*>(v)->emplace_back();
    };
    r.array_at = [](const void* v, size_t i) -> const void* {
      return &(*static_cast<const std::vector<S>*>(v))[i];
    };
    return *this;
  }
  // A member read and written by functions of its own; `check` (optional) validates it.
  template <typename M>
  FieldList& Custom(std::string key, M T::*m, std::function<void(const JsonPath&, M&)> read,
                    std::function<Json(const M&)> write,
                    std::function<void(const M&, const FieldScope&)> check = {},
                    std::string doc = "") {
    FieldRow& r = Add(Row(FieldRow::Kind::kCustom, std::move(key), std::move(doc), Access(m)));
    r.read = [read](const JsonPath& j, void* p) { read(j, *static_cast<M*>(p)); };
    r.write = [write](const void* p) { return write(*static_cast<const M*>(p)); };
    if (check) {
      r.check = [check](const void* p, const FieldScope& s) {
        check(*static_cast<const M*>(p), s);
      };
    }
    return *this;
  }
  // A key whose value maps onto several members: the functions get the whole struct (read
  // gets it with the fields before this one already read). `check` gets the struct's scope.
  FieldList& Custom(std::string key, std::function<void(const JsonPath&, T&)> read,
                    std::function<Json(const T&)> write,
                    std::function<void(const T&, const FieldScope&)> check = {},
                    std::string doc = "") {
    FieldRow& r = Add(
        Row(FieldRow::Kind::kCustom, std::move(key), std::move(doc), [](void* o) { return o; }));
    r.whole_struct = true;
    r.read = [read](const JsonPath& j, void* p) { read(j, *static_cast<T*>(p)); };
    r.write = [write](const void* p) { return write(*static_cast<const T*>(p)); };
    if (check) {
      r.check = [check](const void* p, const FieldScope& s) {
        check(*static_cast<const T*>(p), s);
      };
    }
    return *this;
  }

  // --- options of the field added last ----------------------------------------------------
  // The JSON must give it ("required key is missing" otherwise).
  FieldList& Required() {
    Last().required = true;
    return *this;
  }
  // The field applies only where `applies` holds: written and validated only then (reading
  // reads it wherever given; a BeforeRead/Check says when giving it is wrong).
  FieldList& When(std::function<bool(const T&)> applies) {
    Last().applies = [applies](const void* o) { return applies(*static_cast<const T*>(o)); };
    return *this;
  }

  // --- the struct as a whole ---------------------------------------------------------------
  // Checks and AfterRead hooks run where they are listed: reading runs each once the fields
  // (and hooks) listed before it are done, so a check placed early fails before later fields
  // are read; Validate runs the checks in list order too.
  //
  // A check across fields, run while reading (the scope then knows what the JSON gave) and by
  // Validate. It throws through scope.Fail(key, what).
  FieldList& Check(std::function<void(const T&, const FieldScope&)> check) {
    FieldRow& r = Add(Row(FieldRow::Kind::kCheck, "", "", [](void* o) { return o; }));
    r.whole_struct = true;
    r.check = [check](const void* o, const FieldScope& s) { check(*static_cast<const T*>(o), s); };
    return *this;
  }
  // Runs on the JSON object before any field is read (keys that exclude each other, say).
  FieldList& BeforeRead(std::function<void(const JsonPath&)> hook) {
    before_read_.push_back(std::move(hook));
    return *this;
  }
  // Runs while reading, after the fields listed before it (defaults that depend on the JSON);
  // Validate skips it.
  FieldList& AfterRead(std::function<void(const JsonPath&, T&)> hook) {
    FieldRow& r = Add(Row(FieldRow::Kind::kAfterRead, "", "", [](void* o) { return o; }));
    r.read = [hook](const JsonPath& j, void* o) { hook(j, *static_cast<T*>(o)); };
    return *this;
  }
  // Accepts `key` without a field of this list (its reader reads it elsewhere).
  FieldList& AllowKey(std::string key) {
    extra_keys_.push_back(std::move(key));
    return *this;
  }

  // --- use ----------------------------------------------------------------------------------
  // Reads the JSON object `json` (unknown keys rejected) over T's defaults.
  T Read(const JsonPath& json) const {
    T out{};
    Read(json, &out);
    return out;
  }
  // Reads `json` over what `out` holds.
  void Read(const JsonPath& json, T* out) const { ReadObject(json, out, true); }
  // The same without the unknown-key check (a caller that reads more keys of the object).
  void ReadFields(const JsonPath& json, T* out) const { ReadObject(json, out, false); }
  // Throws InputError "<where>: <key path>: <what>" at the first field out of its range or
  // rule, or the first failing Check.
  void Validate(const T& value, const std::string& where) const {
    ValidateObject(&value, FieldScope(where, ""));
  }
  void Validate(const T& value, const FieldScope& scope) const { ValidateObject(&value, scope); }
  // The JSON object (a core::Json) Read reads back to an equal struct (every applicable
  // field written). Deduced, so that this header needs no complete Json type.
  auto Write(const T& value) const { return WriteJson(&value); }

 private:
  template <typename M>
  static std::function<void*(void*)> Access(M T::*m) {
    return [m](void* o) -> void* { return &(static_cast<T*>(o)->*m); };
  }
  FieldList& Simple(FieldRow::Kind kind, std::string key, std::function<void*(void*)> member,
                    std::string doc, Range range) {
    FieldRow& r = Add(Row(kind, std::move(key), std::move(doc), member));
    r.range = range;
    return *this;
  }
  FieldList& Fixed(std::string key, std::function<void*(void*)> member, int size, bool is_float,
                   Range range, std::string doc) {
    Simple(FieldRow::Kind::kFixed, std::move(key), std::move(member), std::move(doc), range);
    Last().size = size;
    Last().is_float = is_float;
    return *this;
  }
};

}  // namespace axisbench::core
