#include "axisbench/core/error.hpp"

namespace axisbench::core::detail {

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& message) {
  throw InternalError(std::string("internal check failed: ") + condition + " at " + file + ":" +
                      std::to_string(line) + (message.empty() ? "" : ": " + message));
}

}  // namespace axisbench::core::detail
