#include "axisbench/cue/cue_type.hpp"

#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>

#include "axisbench/core/error.hpp"
#include "axisbench/cue/axis_cue.hpp"
#include "axisbench/cue/cue_spec.hpp"
#include "axisbench/cue/plucker.hpp"
#include "axisbench/cue/reticle.hpp"
#include "axisbench/cue/trace.hpp"

namespace axisbench::cue {
namespace {

struct Table {
  std::mutex mutex;
  std::vector<const CueType*> rows;
  std::deque<CueType> registered;  // a deque keeps the rows' addresses
};

Table& TheTable() {
  // The built-in types, in the order of their presets in BuiltinCueNames: the only list of them.
  static Table table{.rows = {&AxisCueType(), &ReticleCueType(), &TraceCueType(),
                              &PluckerCueType()}};
  return table;
}

bool ValidTypeName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

}  // namespace

const char* CueDtypeName(CueDtype dtype) {
  switch (dtype) {
    case CueDtype::kUint8:
      return "uint8";
    case CueDtype::kFloat32:
      return "float32";
  }
  throw InternalError("unnamed cue dtype");
}

const char* CueKindName(CueKind kind) {
  switch (kind) {
    case CueKind::kImage:
      return "image";
    case CueKind::kOverlay:
      return "overlay";
    case CueKind::kRays:
      return "rays";
  }
  throw InternalError("unnamed cue kind");
}

core::Json CueFormatToJson(const CueFormat& f) {
  return {{"dtype", CueDtypeName(f.dtype)}, {"channels", f.channels}, {"kind", CueKindName(f.kind)}};
}

std::vector<const CueType*> CueTypes() {
  Table& t = TheTable();
  const std::lock_guard lock(t.mutex);
  return t.rows;
}

const CueType* FindCueType(std::string_view name) {
  for (const CueType* row : CueTypes()) {
    if (row->name == name) return row;
  }
  return nullptr;
}

const CueType* FindCueTypeOf(const std::type_info& config_type) {
  for (const CueType* row : CueTypes()) {
    if (*row->config_type == config_type) return row;
  }
  return nullptr;
}

const CueType& RegisterCueType(CueType row) {
  const std::string where = "cue type '" + row.name + "'";
  if (!ValidTypeName(row.name)) throw InputError(where + ": the name must be non-empty [a-z0-9_]");
  if (FindCueType(row.name) != nullptr) throw InputError(where + ": the name is taken");
  if (row.config_type == nullptr || FindCueTypeOf(*row.config_type) != nullptr) {
    throw InputError(where + ": its config type is missing or has a row already");
  }
  if (!row.parse || !row.write || !row.validate || !row.equal || !row.format || !row.needs ||
      !row.compute) {
    throw InputError(where + ": a function of the row is missing (only preview may be)");
  }
  const std::vector<std::string> taken = BuiltinCueNames();
  for (const auto& [name, config] : row.presets) {
    for (const auto& t : taken) {
      if (t == name) throw InputError(where + ": preset name '" + name + "' is taken");
    }
    row.validate(config, where + ": preset '" + name + "'");
  }
  Table& t = TheTable();
  const std::lock_guard lock(t.mutex);
  t.registered.push_back(std::move(row));
  t.rows.push_back(&t.registered.back());
  return t.registered.back();
}

}  // namespace axisbench::cue
