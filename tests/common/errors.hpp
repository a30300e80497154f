#pragma once
// The message of the exception a callable throws, for asserting on error texts.

#include <functional>
#include <string>

#include "axisbench/core/error.hpp"

namespace axisbench::testing {

// What `f` throws as E (InputError by default), or "(nothing thrown)". Other exceptions
// propagate and fail the test.
template <typename E = InputError>
std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

}  // namespace axisbench::testing
