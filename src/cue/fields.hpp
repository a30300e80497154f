#pragma once
// The glue between a cue type's one field list (core::FieldList, core/fields.hpp) and its row:
// parse (unknown keys named, types and ranges checked), validate and write all come from the
// list. The entry keys every cue has (kCueEntryKeys: name, type, format) are allowed here.

#include <nlohmann/json.hpp>
#include <string>

#include "axisbench/core/fields.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue::fields {

// An empty list of `Config` that accepts the entry keys of a cue.
template <class Config>
core::FieldList<Config> CueFieldList() {
  core::FieldList<Config> list;
  for (std::string_view key : kCueEntryKeys) list.AllowKey(std::string(key));
  return list;
}

// A colour [r, g, b], each 0..255, as a field of `list`.
template <class Config>
core::FieldList<Config>& Colour(core::FieldList<Config>& list, std::string key, Rgb Config::*m,
                                std::string doc) {
  return list.Custom(
      std::move(key), m,
      std::function<void(const core::JsonPath&, Rgb&)>([](const core::JsonPath& c, Rgb& v) {
        if (!c.value().is_array() || c.size() != 3) {
          c.Fail("expected [r, g, b] with values 0..255, got " + c.value().dump());
        }
        for (size_t k = 0; k < 3; ++k) {
          const int x = c[k].Int();
          if (x < 0 || x > 255) c[k].Fail("value " + std::to_string(x) + " out of range [0, 255]");
          v[k] = static_cast<uint8_t>(x);
        }
      }),
      std::function<core::Json(const Rgb&)>(
          [](const Rgb& v) { return core::Json::array({v[0], v[1], v[2]}); }),
      {}, std::move(doc));
}

// Sets t's parse, validate and write from `list` (a function-local static: it must outlive t).
template <class Config>
void SetFieldFunctions(TypedCueType<Config>* t, const core::FieldList<Config>& list) {
  t->parse = [&list](const core::JsonPath& j) { return list.Read(j); };
  t->validate = [&list](const Config& c, const std::string& where) { list.Validate(c, where); };
  t->write = [&list](const Config& c, core::Json* j) {
    const core::Json fields = list.Write(c);  // kept alive while its items are walked
    for (const auto& [key, value] : fields.items()) (*j)[key] = value;
  };
}

}  // namespace axisbench::cue::fields
