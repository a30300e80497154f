#pragma once
// Errors of axisbench. Library code throws; only the episode runner and the command catch.

#include <stdexcept>
#include <string>

namespace axisbench {

// A runtime failure (a server went away, EGL could not start). The command exits 1.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input: a file, key or value that the user supplied is wrong. The message names the
// file, the key path or element, and the bad value. The command exits 2.
class InputError : public Error {
 public:
  using Error::Error;
};

// A broken internal invariant (a bug in axisbench, not in the input).
class InternalError : public Error {
 public:
  using Error::Error;
};

namespace core::detail {
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file, int line,
                                    const std::string& message);
}  // namespace core::detail

}  // namespace axisbench

// Always-on invariant check (stays in Release builds, unlike assert()).
#define AXB_CHECK(condition, message)                                                 \
  do {                                                                                \
    if (!(condition)) {                                                               \
      ::axisbench::core::detail::ThrowCheckFailure(#condition, __FILE__, __LINE__,    \
                                                   (message));                        \
    }                                                                                 \
  } while (false)
