#pragma once
// JSON helpers: reading files and typed access with key-path error messages.

#include <filesystem>
#include <initializer_list>
#include <string>
#include <span>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace axisbench::core {

using Json = nlohmann::json;

// Reads and parses a JSON file. Throws InputError naming the file (and the parse position).
Json ReadJsonFile(const std::filesystem::path& path);

// Writes `value` to `path` atomically (temporary file, then rename), pretty-printed.
void WriteJsonFile(const std::filesystem::path& path, const Json& value);

// A cursor into a JSON document that remembers where it is, so errors can say
// "tasks/pick.json: objects[2].mass: expected a number, got \"heavy\"".
class JsonPath {
 public:
  JsonPath(const Json& value, std::string source, std::string path = "");

  const Json& value() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }

  bool Has(std::string_view key) const;
  JsonPath operator[](std::string_view key) const;  // throws if missing
  JsonPath operator[](size_t index) const;           // throws if out of range
  size_t size() const;                                // array or object size

  double Number() const;
  double Number(double min, double max) const;  // inclusive range check
  int Int() const;
  bool Bool() const;
  std::string String() const;

  // Value of `key` if present, otherwise `fallback`.
  double NumberOr(std::string_view key, double fallback) const;
  int IntOr(std::string_view key, int fallback) const;
  bool BoolOr(std::string_view key, bool fallback) const;
  std::string StringOr(std::string_view key, std::string fallback) const;

  // Throws if this object has a key not in `allowed`.
  void RequireKeys(std::initializer_list<std::string_view> allowed) const;
  void RequireKeys(std::span<const std::string_view> allowed) const;

  [[noreturn]] void Fail(const std::string& what) const;

 private:
  const Json* value_;
  std::string source_;
  std::string path_;
};

}  // namespace axisbench::core
