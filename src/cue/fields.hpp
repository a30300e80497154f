#pragma once
// One field list per cue config (in the spirit of Drake's Serialize(Archive*)): a type's file
// writes its fields once, as a generic callable `fields(config, visitor)` calling
//   v.Number(key, c.member, range)   v.Int(key, c.member, range)   v.Bool(key, c.member)
//   v.Choice(key, c.member, choices) v.Color(key, c.member)
// and SetFieldFunctions turns that list into the row's parse (unknown keys named, types
// checked), validate (the ranges, stated once) and write. A cross-field rule goes in `extra`.

#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue::fields {

// [lo, hi], or (lo, hi] with lo_open.
struct Range {
  double lo = 0.0, hi = 0.0;
  bool lo_open = false;

  bool Holds(double v) const { return (lo_open ? v > lo : v >= lo) && v <= hi; }
  std::string Text() const {
    std::ostringstream s;
    s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
    return s.str();
  }
};
inline Range Closed(double lo, double hi) { return {lo, hi, false}; }
inline Range AboveTo(double lo, double hi) { return {lo, hi, true}; }

template <typename E>
using Choices = std::vector<std::pair<E, const char*>>;

template <typename E>
const char* ChoiceName(E value, const Choices<E>& choices) {
  for (const auto& [v, name] : choices) {
    if (v == value) return name;
  }
  throw InternalError("cue config: unnamed choice");
}

// fail(key, need, got) reports an out-of-range value and throws.
using Fail = std::function<void(const char* key, const std::string& need, const std::string& got)>;

template <typename T>
std::string Str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Reads the keys present (absent ones keep their defaults); remembers the keys it knows.
class Reader {
 public:
  explicit Reader(const core::JsonPath& j) : j_(j) {}
  void Number(const char* key, double& v, Range) {
    keys_.push_back(key);
    if (j_.Has(key)) v = j_[key].Number();
  }
  void Int(const char* key, int& v, Range) {
    keys_.push_back(key);
    if (j_.Has(key)) v = j_[key].Int();
  }
  void Bool(const char* key, bool& v) {
    keys_.push_back(key);
    if (j_.Has(key)) v = j_[key].Bool();
  }
  template <typename E>
  void Choice(const char* key, E& v, const Choices<E>& choices) {
    keys_.push_back(key);
    if (!j_.Has(key)) return;
    const std::string s = j_[key].String();
    std::string names;
    for (const auto& [value, name] : choices) {
      if (s == name) {
        v = value;
        return;
      }
      names += std::string(names.empty() ? "" : " or ") + "\"" + name + "\"";
    }
    j_[key].Fail("expected " + names + ", got \"" + s + "\"");
  }
  void Color(const char* key, Rgb& v) {
    keys_.push_back(key);
    if (!j_.Has(key)) return;
    const core::JsonPath c = j_[key];
    if (!c.value().is_array() || c.size() != 3) {
      c.Fail("expected [r, g, b] with values 0..255, got " + c.value().dump());
    }
    for (size_t k = 0; k < 3; ++k) {
      const int x = c[k].Int();
      if (x < 0 || x > 255) c[k].Fail("value " + std::to_string(x) + " out of range [0, 255]");
      v[k] = static_cast<uint8_t>(x);
    }
  }
  const std::vector<std::string_view>& keys() const { return keys_; }

 private:
  const core::JsonPath& j_;
  std::vector<std::string_view> keys_;
};

// Checks the ranges.
class Checker {
 public:
  explicit Checker(const Fail& fail) : fail_(fail) {}
  void Number(const char* key, const double& v, Range r) {
    if (!r.Holds(v)) fail_(key, r.Text(), Str(v));
  }
  void Int(const char* key, const int& v, Range r) {
    if (!r.Holds(v)) fail_(key, r.Text(), Str(v));
  }
  void Bool(const char*, const bool&) {}
  template <typename E>
  void Choice(const char*, const E&, const Choices<E>&) {}
  void Color(const char*, const Rgb&) {}

 private:
  const Fail& fail_;
};

// Writes every field.
class Writer {
 public:
  explicit Writer(core::Json* j) : j_(j) {}
  void Number(const char* key, const double& v, Range) { (*j_)[key] = v; }
  void Int(const char* key, const int& v, Range) { (*j_)[key] = v; }
  void Bool(const char* key, const bool& v) { (*j_)[key] = v; }
  template <typename E>
  void Choice(const char* key, const E& v, const Choices<E>& choices) {
    (*j_)[key] = ChoiceName(v, choices);
  }
  void Color(const char* key, const Rgb& v) { (*j_)[key] = core::Json::array({v[0], v[1], v[2]}); }

 private:
  core::Json* j_;
};

// Runs the ranges of `fields` and then `extra(config, fail)` on `config`.
template <class Config, class Fields, class Extra>
void Check(const Config& config, const Fields& fields, const Extra& extra, const Fail& fail) {
  Checker checker(fail);
  fields(config, checker);
  extra(config, fail);
}

// The fail of ValidateCueSpec and the types' Validate functions: "<where>: <key> must be ...".
inline Fail WhereFail(const std::string& where) {
  return [where](const char* key, const std::string& need, const std::string& got) {
    throw InputError(where + ": " + key + " must be " + need + ", got " + got);
  };
}

// Sets t's parse, validate and write from `fields` and `extra` (a callable
// (const Config&, const Fail&) for rules across fields; [](auto&, auto&) {} if none).
template <class Config, class Fields, class Extra>
void SetFieldFunctions(TypedCueType<Config>* t, Fields fields, Extra extra) {
  t->parse = [fields, extra](const core::JsonPath& j) {
    Config c;
    Reader reader(j);
    fields(c, reader);
    std::vector<std::string_view> allowed(kCueEntryKeys.begin(), kCueEntryKeys.end());
    allowed.insert(allowed.end(), reader.keys().begin(), reader.keys().end());
    j.RequireKeys(allowed);
    const Fail fail = [&j](const char* key, const std::string& need, const std::string& got) {
      if (j.Has(key)) j[key].Fail("must be " + need + ", got " + got);
      j.Fail(std::string(key) + " must be " + need + ", got " + got);
    };
    Check(c, fields, extra, fail);
    return c;
  };
  t->validate = [fields, extra](const Config& c, const std::string& where) {
    Check(c, fields, extra, WhereFail(where));
  };
  t->write = [fields](const Config& c, core::Json* j) {
    Writer writer(j);
    fields(c, writer);
  };
}

}  // namespace axisbench::cue::fields
