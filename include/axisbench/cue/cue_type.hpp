#pragma once
// The cue-type table (in the spirit of MuJoCo's plugin rows): each cue type is one row of
// functions on its own config struct, defined in the type's own file (axis_cue.cpp,
// reticle.cpp, trace.cpp, plucker.cpp). The row is the only place a type is known: parsing
// and writing cue specs (cue_spec.hpp), computing them (cue.hpp), their output format (what
// the HDF5 `cues` attribute and the policy observation carry), what inputs they need and the
// preview `axisbench render` draws. No code outside a row branches on the type.
//
// The built-in rows are axis, reticle, trace and plucker (cue_type.cpp lists them, in that
// order); RegisterCueType adds more (a test's own type, a user's plugin) before any spec of
// that type is parsed or built.

#include <any>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <typeinfo>
#include <utility>
#include <vector>

#include "axisbench/core/image.hpp"
#include "axisbench/core/json.hpp"

namespace axisbench::cue {

struct CueInputs;  // cue.hpp
struct CueOutput;  // cue.hpp

using Rgb = std::array<uint8_t, 3>;

enum class CueDtype {
  kUint8,    // CueOutput::image, H x W x 3 (the view's size)
  kFloat32,  // CueOutput::values, values_height x values_width x channels (a grid of its own)
};

enum class CueKind {
  kImage,    // "image": an RGB picture sent beside the view's RGB
  kOverlay,  // "overlay": the view's RGB with the cue drawn on it (replaces the RGB)
  kRays,     // "rays": per-pixel [d, c x d] in the base frame (plucker.hpp)
};

// What one frame of a cue is: its element type, channels and value meaning. The frame's size
// follows from the dtype: uint8 cues have the view's H x W, float32 cues the grid their output
// names (CueOutput::FrameShape).
struct CueFormat {
  CueDtype dtype = CueDtype::kUint8;
  int channels = 3;
  CueKind kind = CueKind::kImage;

  bool operator==(const CueFormat&) const = default;
};

const char* CueDtypeName(CueDtype dtype);  // "uint8", "float32" (numpy's names)
const char* CueKindName(CueKind kind);     // "image", "overlay", "rays"
// {"dtype": "uint8", "channels": 3, "kind": "image"}
core::Json CueFormatToJson(const CueFormat& format);

// The inputs a cue reads besides the camera and the TCP pose (CueInputs).
struct CueNeeds {
  bool rgb = false;    // the view's RGB (overlay cues)
  bool depth = false;  // the view's metric depth (the renderer makes it only when asked)
  int history = 1;     // control steps of TCP history (1: the current step only)

  bool operator==(const CueNeeds&) const = default;
};

// Keys every cue entry may hold besides its type's parameters (cue_spec.hpp).
inline constexpr std::array<std::string_view, 3> kCueEntryKeys = {"name", "type", "format"};

// One row of the table, its config held as std::any (the type's own struct). Rows are made
// with MakeCueType from a TypedCueType; each function may assume the std::any holds the
// row's config.
struct CueType {
  std::string name;  // the JSON `type`: [a-z0-9_]+
  const std::type_info* config_type = nullptr;
  std::vector<std::pair<std::string, std::any>> presets;  // built-in named configs, in order
  std::function<std::any(const core::JsonPath& entry)> parse;
  std::function<void(const std::any& config, core::Json* entry)> write;
  std::function<void(const std::any& config, const std::string& where)> validate;
  std::function<bool(const std::any& a, const std::any& b)> equal;
  std::function<CueFormat(const std::any& config)> format;
  std::function<CueNeeds(const std::any& config)> needs;
  std::function<void(const std::any& config, const CueInputs& in, CueOutput* out)> compute;
  std::function<void(const std::any& config, const CueOutput& out, core::Image* preview)> preview;
};

// A row written against the type's own `Config` (copyable, with operator==).
template <class Config>
struct TypedCueType {
  std::string name;
  std::vector<std::pair<std::string, Config>> presets;
  // Reads the type's parameters from a cue entry (an object; absent keys keep Config's
  // defaults) and checks them: throws InputError naming the entry's source and key path for
  // an unknown key (kCueEntryKeys are allowed), a wrong type or an out-of-range value.
  std::function<Config(const core::JsonPath& entry)> parse;
  // Adds every parameter to `entry` (which already holds name and type).
  std::function<void(const Config&, core::Json* entry)> write;
  // Throws InputError naming `where` and the key for an out-of-range parameter.
  std::function<void(const Config&, const std::string& where)> validate;
  std::function<CueFormat(const Config&)> format;
  std::function<CueNeeds(const Config&)> needs;
  // Computes one frame into `out` (buffers reused). The config has been validated where the
  // spec was made; this checks the inputs only (InputError if one the type needs is missing).
  std::function<void(const Config&, const CueInputs&, CueOutput*)> compute;
  // What `axisbench render` draws for a frame: RGB, the output's size. Empty: the uint8 image.
  std::function<void(const Config&, const CueOutput&, core::Image*)> preview;
};

template <class Config>
CueType MakeCueType(TypedCueType<Config> t) {
  auto get = [](const std::any& a) -> const Config& { return std::any_cast<const Config&>(a); };
  CueType row;
  row.name = std::move(t.name);
  row.config_type = &typeid(Config);
  for (auto& [name, config] : t.presets) row.presets.emplace_back(name, std::any(config));
  row.parse = [f = t.parse](const core::JsonPath& j) { return std::any(f(j)); };
  row.write = [f = t.write, get](const std::any& c, core::Json* j) { f(get(c), j); };
  row.validate = [f = t.validate, get](const std::any& c, const std::string& w) { f(get(c), w); };
  row.equal = [get](const std::any& a, const std::any& b) { return get(a) == get(b); };
  row.format = [f = t.format, get](const std::any& c) { return f(get(c)); };
  row.needs = [f = t.needs, get](const std::any& c) { return f(get(c)); };
  row.compute = [f = t.compute, get](const std::any& c, const CueInputs& in, CueOutput* out) {
    f(get(c), in, out);
  };
  if (t.preview) {
    row.preview = [f = t.preview, get](const std::any& c, const CueOutput& o, core::Image* p) {
      f(get(c), o, p);
    };
  }
  return row;
}

// The table: the built-in rows, then the registered ones, in order.
std::vector<const CueType*> CueTypes();
// The row named `name`, or nullptr.
const CueType* FindCueType(std::string_view name);
// The row whose config is of C++ type `config_type`, or nullptr.
const CueType* FindCueTypeOf(const std::type_info& config_type);
// Adds `row` to the table and returns it (its address stays valid). Throws InputError if its
// name is not [a-z0-9_]+ or taken, a preset name is taken, its config type has a row already,
// or a function other than preview is missing. Register before specs of the type are parsed;
// not to be called while other threads use the table.
const CueType& RegisterCueType(CueType row);

}  // namespace axisbench::cue
