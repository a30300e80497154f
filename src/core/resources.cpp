#include "axisbench/core/resources.hpp"

#include <cstdlib>

#include "axisbench/core/error.hpp"

namespace axisbench::core {

std::filesystem::path ResourceRoot() {
  if (const char* env = std::getenv("AXISBENCH_ROOT"); env != nullptr && *env != '\0') {
    return env;
  }
  return AXISBENCH_SOURCE_ROOT;
}

std::filesystem::path ResolveResource(const std::filesystem::path& path) {
  if (std::filesystem::exists(path)) return path;
  if (path.is_relative()) {
    const auto in_root = ResourceRoot() / path;
    if (std::filesystem::exists(in_root)) return in_root;
  }
  throw InputError(path.string() + ": file not found (also looked under " +
                   ResourceRoot().string() + ")");
}

std::string Version() { return AXISBENCH_VERSION; }

}  // namespace axisbench::core
