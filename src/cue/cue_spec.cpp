#include "axisbench/cue/cue_spec.hpp"

#include <nlohmann/json.hpp>
#include <utility>

#include "axisbench/core/error.hpp"

namespace axisbench::cue {
namespace {

using core::Json;
using core::JsonPath;

// Suffixes the views' own arrays use (obs/agentview_rgb, observation/image_intrinsics).
const char* kReservedNames[] = {"rgb", "intrinsics", "extrinsics"};

bool ValidName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

// Why `name` cannot name a cue, or "".
std::string NameProblem(const std::string& name) {
  if (!ValidName(name)) return "'" + name + "' must be non-empty [a-z0-9_]";
  for (const char* reserved : kReservedNames) {
    if (name == reserved) return "'" + name + "' is reserved (rgb, intrinsics, extrinsics)";
  }
  return "";
}

std::string TypeNames() {
  std::string out;
  for (const CueType* t : CueTypes()) out += (out.empty() ? "" : ", ") + t->name;
  return out;
}

}  // namespace

const CueType& CueSpec::row() const {
  if (type == nullptr) throw InternalError("cue '" + name + "': spec without a type");
  return *type;
}

bool CueSpec::operator==(const CueSpec& other) const {
  if (name != other.name || type != other.type) return false;
  return type == nullptr || type->equal(config, other.config);
}

CueSpec MakeCueSpecFromAny(std::string name, std::any config) {
  const CueType* type = FindCueTypeOf(config.type());
  if (type == nullptr) {
    throw InputError("cue '" + name + "': no cue type has a config of this C++ type");
  }
  CueSpec s;
  s.name = std::move(name);
  s.type = type;
  s.config = std::move(config);
  ValidateCueSpec(s, "cue '" + s.name + "'");
  return s;
}

std::vector<std::string> BuiltinCueNames() {
  std::vector<std::string> out;
  for (const CueType* t : CueTypes()) {
    for (const auto& p : t->presets) out.push_back(p.first);
  }
  return out;
}

std::string BuiltinCueList() {
  std::string out;
  for (const auto& n : BuiltinCueNames()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::optional<CueSpec> BuiltinCue(const std::string& name) {
  for (const CueType* t : CueTypes()) {
    for (const auto& [preset, config] : t->presets) {
      if (preset == name) {
        CueSpec s;
        s.name = name;
        s.type = t;
        s.config = config;  // valid: RegisterCueType checks the presets
        return s;
      }
    }
  }
  return std::nullopt;
}

std::vector<CueSpec> DefaultCues() { return {*BuiltinCue("axis_cue")}; }

void ValidateCueSpec(const CueSpec& s, const std::string& where) {
  const std::string problem = NameProblem(s.name);
  if (!problem.empty()) throw InputError(where + ": cue name " + problem);
  s.row().validate(s.config, where);
}

CueSpec ParseCueSpec(const JsonPath& j) {
  if (j.value().is_string()) {
    const std::string name = j.String();
    auto b = BuiltinCue(name);
    if (!b) {
      j.Fail("unknown built-in cue '" + name + "' (built-ins: " + BuiltinCueList() + ")");
    }
    return *b;
  }
  if (!j.value().is_object()) j.Fail("expected a preset name or an object {name, type, ...}");
  CueSpec s;
  s.name = j["name"].String();
  const std::string problem = NameProblem(s.name);
  if (!problem.empty()) j["name"].Fail(problem);
  const std::string type = j["type"].String();
  s.type = FindCueType(type);
  if (s.type == nullptr) j["type"].Fail("unknown cue type '" + type + "' (" + TypeNames() + ")");
  s.config = s.type->parse(j);  // checks the keys and ranges
  if (j.Has("format")) {
    const Json expected = CueFormatToJson(s.format());
    if (j["format"].value() != expected) {
      j["format"].Fail("does not match the type's format " + expected.dump() + ", got " +
                       j["format"].value().dump());
    }
  }
  return s;
}

std::vector<CueSpec> ParseCueList(const JsonPath& j) {
  if (!j.value().is_array()) j.Fail("expected an array of cues (preset names or objects)");
  std::vector<CueSpec> out;
  for (size_t i = 0; i < j.size(); ++i) {
    CueSpec s = ParseCueSpec(j[i]);
    for (const auto& o : out) {
      if (o.name == s.name) j[i].Fail("duplicate cue name '" + s.name + "'");
    }
    out.push_back(std::move(s));
  }
  return out;
}

Json CueSpecToJson(const CueSpec& s) {
  Json j = {{"name", s.name}, {"type", s.row().name}};
  s.row().write(s.config, &j);
  return j;
}

Json CueListToJson(const std::vector<CueSpec>& cues) {
  Json a = Json::array();
  for (const auto& c : cues) a.push_back(CueSpecToJson(c));
  return a;
}

Json CueRecordJson(const CueSpec& s) {
  Json j = CueSpecToJson(s);
  j["format"] = CueFormatToJson(s.format());
  return j;
}

Json CueRecordListJson(const std::vector<CueSpec>& cues) {
  Json a = Json::array();
  for (const auto& c : cues) a.push_back(CueRecordJson(c));
  return a;
}

std::vector<CueSpec> SelectCues(const std::vector<std::string>& names,
                                const std::vector<CueSpec>& defined) {
  std::vector<CueSpec> out;
  for (const auto& name : names) {
    for (const auto& o : out) {
      if (o.name == name) throw InputError("--cues: '" + name + "' given twice");
    }
    const CueSpec* found = nullptr;
    for (const auto& d : defined) {
      if (d.name == name) found = &d;
    }
    if (found != nullptr) {
      out.push_back(*found);
      continue;
    }
    auto b = BuiltinCue(name);
    if (!b) {
      std::string known;
      for (const auto& d : defined) known += (known.empty() ? "" : ", ") + d.name;
      for (const auto& n : BuiltinCueNames()) {
        bool dup = false;
        for (const auto& d : defined) dup = dup || d.name == n;
        if (!dup) known += (known.empty() ? "" : ", ") + n;
      }
      throw InputError("--cues: unknown cue '" + name + "' (known: " + known + ")");
    }
    out.push_back(*b);
  }
  return out;
}

std::vector<CueSpec> MergeCueLists(const std::vector<CueSpec>& first,
                                   const std::vector<CueSpec>& then) {
  std::vector<CueSpec> out = first;
  for (const auto& c : then) {
    bool have = false;
    for (const auto& f : first) have = have || f.name == c.name;
    if (!have) out.push_back(c);
  }
  return out;
}

std::vector<std::string> SplitCueNames(const std::string& list, const std::string& option) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = list.find(',', start);
    const std::string item =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw InputError(option + ": empty cue name in '" + list + "'");
    out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace axisbench::cue
