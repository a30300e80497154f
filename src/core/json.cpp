#include "axisbench/core/json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "axisbench/core/error.hpp"

namespace axisbench::core {

Json ReadJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open file");
  try {
    return Json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": invalid JSON: " + e.what());
  }
}

void WriteJsonFile(const std::filesystem::path& path, const Json& value) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(tmp.string() + ": cannot open for writing");
    out << value.dump(2) << "\n";
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

JsonPath::JsonPath(const Json& value, std::string source, std::string path)
    : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

void JsonPath::Fail(const std::string& what) const {
  throw InputError(source_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " + what);
}

bool JsonPath::Has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

JsonPath JsonPath::operator[](std::string_view key) const {
  if (!value_->is_object()) Fail("expected an object, got " + value_->dump());
  auto it = value_->find(key);
  const std::string child = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  if (it == value_->end()) {
    throw InputError(source_ + ": " + child + ": required key is missing");
  }
  return JsonPath(*it, source_, child);
}

JsonPath JsonPath::operator[](size_t index) const {
  if (!value_->is_array()) Fail("expected an array, got " + value_->dump());
  if (index >= value_->size()) Fail("index " + std::to_string(index) + " out of range");
  return JsonPath((*value_)[index], source_, path_ + "[" + std::to_string(index) + "]");
}

size_t JsonPath::size() const {
  if (!value_->is_array() && !value_->is_object()) Fail("expected an array or object");
  return value_->size();
}

double JsonPath::Number() const {
  if (!value_->is_number()) Fail("expected a number, got " + value_->dump());
  return value_->get<double>();
}

double JsonPath::Number(double min, double max) const {
  const double v = Number();
  if (!(v >= min && v <= max)) {
    std::ostringstream s;
    s << "value " << v << " out of range [" << min << ", " << max << "]";
    Fail(s.str());
  }
  return v;
}

int JsonPath::Int() const {
  if (!value_->is_number_integer()) Fail("expected an integer, got " + value_->dump());
  return value_->get<int>();
}

bool JsonPath::Bool() const {
  if (!value_->is_boolean()) Fail("expected true or false, got " + value_->dump());
  return value_->get<bool>();
}

std::string JsonPath::String() const {
  if (!value_->is_string()) Fail("expected a string, got " + value_->dump());
  return value_->get<std::string>();
}

double JsonPath::NumberOr(std::string_view key, double fallback) const {
  return Has(key) ? (*this)[key].Number() : fallback;
}
int JsonPath::IntOr(std::string_view key, int fallback) const {
  return Has(key) ? (*this)[key].Int() : fallback;
}
bool JsonPath::BoolOr(std::string_view key, bool fallback) const {
  return Has(key) ? (*this)[key].Bool() : fallback;
}
std::string JsonPath::StringOr(std::string_view key, std::string fallback) const {
  return Has(key) ? (*this)[key].String() : fallback;
}

void JsonPath::RequireKeys(std::initializer_list<std::string_view> allowed) const {
  RequireKeys(std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

void JsonPath::RequireKeys(std::span<const std::string_view> allowed) const {
  if (!value_->is_object()) Fail("expected an object, got " + value_->dump());
  for (const auto& [key, unused] : value_->items()) {
    bool known = false;
    for (auto a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      (*this)[key].Fail("unknown key (allowed: " + list + ")");
    }
  }
}

}  // namespace axisbench::core
