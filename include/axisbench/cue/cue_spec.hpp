#pragma once
// The cue family: named cue configurations (name = the key suffix of the recorded arrays and
// of the policy observation, a type and its parameters), the built-in presets, and their JSON
// form (read and written here only; tasks/README.md documents the keys).
//
// Types (each one row of the table in cue_type.hpp, defined in its own file):
//   axis     AxisGuide (axis_cue.hpp): base-frame axes projected at the TCP, uint8 H x W x 3
//   reticle  AimBot-like line along the tool approach axis to the scene, with a crosshair
//            (reticle.hpp), uint8 H x W x 3
//   trace    TraceVLA-like polyline of the recent projected TCP positions (trace.hpp), uint8
//   plucker  per-pixel camera ray [d, c x d] in the base frame (plucker.hpp), float32 H x W x 6,
//            or size_px x size_px x 6 when it has its own resolution
//
// Built-in presets (BuiltinCue; each row lists its own): axis_cue (concat, EEF-anchored, normalised: AxisGuide as the
// paper's final design), axis_overlay (drawn onto the RGB), axis_center (anchored at the image
// centre), axis_raw (unnormalised projected vectors), reticle, trace (last 10 steps), plucker
// (at the camera's resolution), plucker_64 (at 64 x 64: the bundled BC policy's training
// resolution; 1/16 of the bytes of plucker at 256 x 256).

#include <any>
#include <optional>
#include <string>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/core/json.hpp"
#include "axisbench/cue/cue_type.hpp"

namespace axisbench::cue {

// A named cue: its type's row and that type's config (e.g. AxisCueConfig), validated where it
// was made (ParseCueSpec, MakeCueSpec, BuiltinCue; ValidateCueSpec after changing it by hand).
struct CueSpec {
  std::string name;               // key suffix: obs/<view>_<name>, observation/<image key>_<name>
  const CueType* type = nullptr;  // the row (cue_type.hpp)
  std::any config;                // the row's config struct

  // The config as the row's struct. Throws InternalError if it is not a `C`.
  template <class C>
  const C& config_as() const {
    const C* c = std::any_cast<C>(&config);
    if (c == nullptr) throw InternalError("cue '" + name + "': its config is not the type asked");
    return *c;
  }
  template <class C>
  C& config_as() {
    C* c = std::any_cast<C>(&config);
    if (c == nullptr) throw InternalError("cue '" + name + "': its config is not the type asked");
    return *c;
  }

  const CueType& row() const;  // *type; throws InternalError for a spec without a type
  CueFormat format() const { return row().format(config); }
  CueNeeds needs() const { return row().needs(config); }

  bool operator==(const CueSpec& other) const;
};

// A spec named `name` with `config`, whose row is found by the config's C++ type, validated
// (InputError "cue '<name>': <key> must be ..."). Throws InputError if no row has that config.
CueSpec MakeCueSpecFromAny(std::string name, std::any config);
template <class C>
CueSpec MakeCueSpec(std::string name, C config) {
  return MakeCueSpecFromAny(std::move(name), std::any(std::move(config)));
}

// The names BuiltinCue knows, in the order above.
std::vector<std::string> BuiltinCueNames();
// The same names joined by ", " (messages and help texts).
std::string BuiltinCueList();

// The built-in preset `name`, or nullopt.
std::optional<CueSpec> BuiltinCue(const std::string& name);

// The default cue list of a task: {axis_cue}.
std::vector<CueSpec> DefaultCues();

// Reads one entry of a cue list: a string names a built-in preset; an object holds `name`,
// `type` (a row's name: "axis", "reticle", "trace", "plucker", or a registered one), that
// type's parameters (the fields of its config struct, same names; colours as [r, g, b]
// 0..255; axis `anchor` "eef"|"center", `inject` "concat"|"overlay") and optionally `format`
// (as CueRecordJson writes it; it must equal the type's format for these parameters).
// Unknown keys, wrong types, out-of-range values, names that are not [a-z0-9_]+ and the
// reserved names rgb, intrinsics, extrinsics throw InputError naming the source and the key
// path.
CueSpec ParseCueSpec(const core::JsonPath& json);

// Reads a cue list (an array of entries); duplicate names throw.
std::vector<CueSpec> ParseCueList(const core::JsonPath& json);

// The full configuration of `spec` as an object ParseCueSpec reads back to an equal spec.
core::Json CueSpecToJson(const CueSpec& spec);
core::Json CueListToJson(const std::vector<CueSpec>& cues);

// CueSpecToJson plus "format": CueFormatToJson(spec.format()) (the HDF5 `cues` attribute:
// readers learn each cue's dtype, channels and meaning from it). ParseCueSpec reads it back.
core::Json CueRecordJson(const CueSpec& spec);
core::Json CueRecordListJson(const std::vector<CueSpec>& cues);

// Throws InputError (prefixed by `where`) for a bad name or an out-of-range parameter.
void ValidateCueSpec(const CueSpec& spec, const std::string& where);

// Resolves `names` (e.g. from --cues a,b): each is looked up in `defined` (a task's or sweep's
// list) first, then among the built-in presets. Throws InputError naming the unknown name and
// the choices, or a name given twice.
std::vector<CueSpec> SelectCues(const std::vector<std::string>& names,
                                const std::vector<CueSpec>& defined);

// `first`, then the entries of `then` whose names `first` does not hold.
std::vector<CueSpec> MergeCueLists(const std::vector<CueSpec>& first,
                                   const std::vector<CueSpec>& then);

// Splits "a,b,c" into names (empty items throw InputError naming `option`).
std::vector<std::string> SplitCueNames(const std::string& list, const std::string& option);

}  // namespace axisbench::cue
