#include "axisbench/core/fields.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include "axisbench/core/error.hpp"

namespace axisbench::core {
namespace {

using Kind = FieldRow::Kind;

constexpr size_t kNoChoice = static_cast<size_t>(-1);

std::string Join(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  if (!key.empty() && key.front() == '[') return path + std::string(key);
  return path + "." + std::string(key);
}

// The words JsonPath::Number(min, max) uses, so that both read alike.
std::string OutOfRange(double v, const Range& range) {
  std::ostringstream s;
  s << "value " << v << " out of range " << range.ToString();
  return s.str();
}

std::string OutOfRange(int v, int min, int max) {
  return "value " + std::to_string(v) + " out of range [" + std::to_string(min) + ", " +
         std::to_string(max) + "]";
}

double ReadNumber(const JsonPath& j, const Range& range) {
  if (!range.min_open && !range.max_open) return j.Number(range.min, range.max);
  const double v = j.Number();
  if (!range.Contains(v)) j.Fail(OutOfRange(v, range));
  return v;
}

std::string ChoiceList(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += std::string(out.empty() ? "" : " or ") + "\"" + n + "\"";
  return out;
}

// The fixed-size row's element k as a double.
double FixedAt(const FieldRow& row, const void* member, int k) {
  return row.is_float ? static_cast<double>(static_cast<const float*>(member)[k])
                      : static_cast<const double*>(member)[k];
}

void* Member(const FieldRow& row, const void* object) {
  // Reading and writing share the accessor; writing never modifies through it.
  return row.member(const_cast<void*>(object));
}

void ReadRow(const FieldRow& row, const JsonPath& j, void* object) {
  void* m = Member(row, object);
  if (row.kind == Kind::kInline) {
    row.sub->ReadObject(j, m, /*check_keys=*/false);
    return;
  }
  if (!j.Has(row.key)) {
    if (row.required) j[row.key];  // throws "required key is missing"
    return;
  }
  const JsonPath v = j[row.key];
  switch (row.kind) {
    case Kind::kNumber:
      *static_cast<double*>(m) = ReadNumber(v, row.range);
      break;
    case Kind::kOptionalNumber:
      *static_cast<std::optional<double>*>(m) = ReadNumber(v, row.range);
      break;
    case Kind::kInt: {
      const int i = v.Int();
      if (i < row.int_min || i > row.int_max) v.Fail(OutOfRange(i, row.int_min, row.int_max));
      *static_cast<int*>(m) = i;
      break;
    }
    case Kind::kBool:
      *static_cast<bool*>(m) = v.Bool();
      break;
    case Kind::kString: {
      std::string s = v.String();
      if (row.string_rule == kNonEmpty && s.empty()) v.Fail("must not be empty");
      *static_cast<std::string*>(m) = std::move(s);
      break;
    }
    case Kind::kNumbers: {
      if (!v.value().is_array()) v.Fail("expected an array of numbers, got " + v.value().dump());
      if (v.size() < row.min_size) {
        v.Fail("expected at least " + std::to_string(row.min_size) + " numbers, got " +
               std::to_string(v.size()));
      }
      std::vector<double> out;
      for (size_t k = 0; k < v.size(); ++k) out.push_back(ReadNumber(v[k], row.range));
      *static_cast<std::vector<double>*>(m) = std::move(out);
      break;
    }
    case Kind::kFixed: {
      if (!v.value().is_array() || static_cast<int>(v.value().size()) != row.size) {
        v.Fail("expected an array of " + std::to_string(row.size) + " numbers, got " +
               v.value().dump());
      }
      for (int k = 0; k < row.size; ++k) {
        const double x = ReadNumber(v[static_cast<size_t>(k)], row.range);
        if (row.is_float) {
          static_cast<float*>(m)[k] = static_cast<float>(x);
        } else {
          static_cast<double*>(m)[k] = x;
        }
      }
      break;
    }
    case Kind::kChoice: {
      const std::string s = v.String();
      for (size_t i = 0; i < row.choices.size(); ++i) {
        if (row.choices[i] == s) {
          row.choice_set(m, i);
          return;
        }
      }
      v.Fail("expected " + ChoiceList(row.choices) + ", got \"" + s + "\"");
    }
    case Kind::kStruct:
      row.sub->ReadObject(v, m, /*check_keys=*/true);
      break;
    case Kind::kArray: {
      if (!v.value().is_array()) v.Fail("expected an array, got " + v.value().dump());
      row.array_clear(m);
      for (size_t k = 0; k < v.size(); ++k) {
        row.sub->ReadObject(v[k], row.array_append(m), /*check_keys=*/true);
      }
      break;
    }
    case Kind::kCustom:
      row.read(v, m);
      break;
    case Kind::kInline:
    case Kind::kCheck:
    case Kind::kAfterRead:
      break;  // handled by ReadObject
  }
}

void WriteRow(const FieldRow& row, const void* object, Json& out) {
  const void* m = Member(row, object);
  switch (row.kind) {
    case Kind::kNumber:
      out[row.key] = *static_cast<const double*>(m);
      break;
    case Kind::kOptionalNumber:
      if (const auto& o = *static_cast<const std::optional<double>*>(m)) out[row.key] = *o;
      break;
    case Kind::kInt:
      out[row.key] = *static_cast<const int*>(m);
      break;
    case Kind::kBool:
      out[row.key] = *static_cast<const bool*>(m);
      break;
    case Kind::kString:
      out[row.key] = *static_cast<const std::string*>(m);
      break;
    case Kind::kNumbers:
      out[row.key] = *static_cast<const std::vector<double>*>(m);
      break;
    case Kind::kFixed: {
      Json a = Json::array();
      for (int k = 0; k < row.size; ++k) a.push_back(FixedAt(row, m, k));
      out[row.key] = std::move(a);
      break;
    }
    case Kind::kChoice: {
      const size_t i = row.choice_get(m);
      if (i == kNoChoice) throw InternalError("field " + row.key + ": a value without a name");
      out[row.key] = row.choices[i];
      break;
    }
    case Kind::kStruct: {
      Json o = Json::object();
      row.sub->WriteObject(m, o);
      out[row.key] = std::move(o);
      break;
    }
    case Kind::kInline:
      row.sub->WriteObject(m, out);
      break;
    case Kind::kArray: {
      Json a = Json::array();
      for (size_t k = 0; k < row.array_size(m); ++k) {
        Json o = Json::object();
        row.sub->WriteObject(row.array_at(m, k), o);
        a.push_back(std::move(o));
      }
      out[row.key] = std::move(a);
      break;
    }
    case Kind::kCustom:
      out[row.key] = row.write(m);
      break;
    case Kind::kCheck:
    case Kind::kAfterRead:
      break;  // not fields
  }
}

void ValidateRow(const FieldRow& row, const void* object, const FieldScope& scope) {
  const void* m = Member(row, object);
  auto in_range = [&](double v, std::string_view key) {
    if (!row.range.Contains(v)) scope.Fail(key, OutOfRange(v, row.range));
  };
  switch (row.kind) {
    case Kind::kNumber:
      in_range(*static_cast<const double*>(m), row.key);
      break;
    case Kind::kOptionalNumber:
      if (const auto& o = *static_cast<const std::optional<double>*>(m)) in_range(*o, row.key);
      break;
    case Kind::kInt: {
      const int i = *static_cast<const int*>(m);
      if (i < row.int_min || i > row.int_max) {
        scope.Fail(row.key, OutOfRange(i, row.int_min, row.int_max));
      }
      break;
    }
    case Kind::kBool:
      break;
    case Kind::kString:
      if (row.string_rule == kNonEmpty && static_cast<const std::string*>(m)->empty()) {
        scope.Fail(row.key, "must not be empty");
      }
      break;
    case Kind::kNumbers: {
      const auto& v = *static_cast<const std::vector<double>*>(m);
      if (v.size() < row.min_size) {
        scope.Fail(row.key, "expected at least " + std::to_string(row.min_size) + " numbers, got " +
                                std::to_string(v.size()));
      }
      for (size_t k = 0; k < v.size(); ++k) {
        in_range(v[k], row.key + "[" + std::to_string(k) + "]");
      }
      break;
    }
    case Kind::kFixed:
      for (int k = 0; k < row.size; ++k) {
        in_range(FixedAt(row, m, k), row.key + "[" + std::to_string(k) + "]");
      }
      break;
    case Kind::kChoice:
      if (row.choice_get(m) == kNoChoice) {
        scope.Fail(row.key, "a value that is none of " + ChoiceList(row.choices));
      }
      break;
    case Kind::kStruct:
      row.sub->ValidateObject(m, scope.Child(row.key));
      break;
    case Kind::kInline:
      row.sub->ValidateObject(m, scope);
      break;
    case Kind::kArray:
      for (size_t k = 0; k < row.array_size(m); ++k) {
        row.sub->ValidateObject(row.array_at(m, k), scope.Child(row.key).Child(k));
      }
      break;
    case Kind::kCustom:
      if (row.check) {
        // A whole-struct custom checks at the struct's scope, a member's at its key.
        row.check(m, row.whole_struct ? scope : scope.Child(row.key));
      }
      break;
    case Kind::kCheck:
    case Kind::kAfterRead:
      break;  // run by ValidateObject
  }
}

}  // namespace

bool Range::Contains(double v) const {
  const bool above = min_open ? v > min : v >= min;
  const bool below = max_open ? v < max : v <= max;
  return above && below;
}

std::string Range::ToString() const {
  std::ostringstream s;
  s << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
  return s.str();
}

FieldScope::FieldScope(std::string where, std::string path, const JsonPath* json)
    : where_(std::move(where)), path_(std::move(path)), json_(json) {}

FieldScope::FieldScope(const JsonPath& json)
    : where_(json.source()), path_(json.path()), json_(&json) {}

void FieldScope::Fail(std::string_view key, const std::string& what) const {
  throw InputError(where_ + ": " + Join(path_, key) + ": " + what);
}

void FieldScope::Fail(const std::string& what) const {
  throw InputError(where_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " + what);
}

bool FieldScope::Given(std::string_view key) const { return json_ != nullptr && json_->Has(key); }

FieldScope FieldScope::Child(std::string_view key) const {
  return FieldScope(where_, Join(path_, key));
}

FieldScope FieldScope::Child(size_t index) const {
  return FieldScope(where_, path_ + "[" + std::to_string(index) + "]");
}

Json FieldListBase::WriteJson(const void* object) const {
  Json out = Json::object();
  WriteObject(object, out);
  return out;
}

FieldRow FieldListBase::Row(FieldRow::Kind kind, std::string key, std::string doc,
                            std::function<void*(void*)> member) {
  FieldRow row;
  row.kind = kind;
  row.key = std::move(key);
  row.doc = std::move(doc);
  row.member = std::move(member);
  return row;
}

FieldRow& FieldListBase::Add(FieldRow row) {
  rows_.push_back(std::move(row));
  return rows_.back();
}

FieldRow& FieldListBase::Last() {
  AXB_CHECK(!rows_.empty(), "a field option before any field");
  return rows_.back();
}

std::vector<std::string> FieldListBase::Keys() const {
  std::vector<std::string> keys;
  for (const FieldRow& row : rows_) {
    if (row.kind == Kind::kCheck || row.kind == Kind::kAfterRead) continue;
    if (row.kind == Kind::kInline) {
      for (auto& k : row.sub->Keys()) keys.push_back(std::move(k));
    } else {
      keys.push_back(row.key);
    }
  }
  keys.insert(keys.end(), extra_keys_.begin(), extra_keys_.end());
  return keys;
}

void FieldListBase::ReadObject(const JsonPath& json, void* object, bool check_keys) const {
  if (!json.value().is_object()) json.Fail("expected an object, got " + json.value().dump());
  if (check_keys) {
    const std::vector<std::string> keys = Keys();
    const std::vector<std::string_view> views(keys.begin(), keys.end());
    json.RequireKeys(views);
  }
  for (const auto& hook : before_read_) hook(json);
  const FieldScope scope(json);
  for (const FieldRow& row : rows_) {
    if (row.kind == Kind::kAfterRead) {
      row.read(json, object);
    } else if (row.kind == Kind::kCheck) {
      row.check(object, scope);
    } else {
      ReadRow(row, json, object);
      // A custom row's own check runs on read too (the same rule either way).
      if (row.kind == Kind::kCustom && row.check && (!row.applies || row.applies(object))) {
        void* m = Member(row, object);
        row.check(m, row.whole_struct ? scope : scope.Child(row.key));
      }
    }
  }
}

void FieldListBase::WriteObject(const void* object, Json& out) const {
  for (const FieldRow& row : rows_) {
    if (row.kind == Kind::kCheck || row.kind == Kind::kAfterRead) continue;
    if (row.applies && !row.applies(object)) continue;
    WriteRow(row, object, out);
  }
}

void FieldListBase::ValidateObject(const void* object, const FieldScope& scope) const {
  for (const FieldRow& row : rows_) {
    if (row.kind == Kind::kAfterRead) continue;
    if (row.kind == Kind::kCheck) {
      row.check(object, scope);
      continue;
    }
    if (row.applies && !row.applies(object)) continue;
    ValidateRow(row, object, scope);
  }
}

}  // namespace axisbench::core
