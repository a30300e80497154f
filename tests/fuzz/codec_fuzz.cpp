// libFuzzer target: the msgpack-numpy decoder and the reply validation, on hostile bytes.
// Built by scripts/fuzz.sh with clang++-14 -fsanitize=fuzzer,address,undefined (not by CMake).
//
// For every input: Decode() either returns a value or throws InputError, and the memory it
// holds at its peak stays within kMaxBytesPerInputByte per input byte (plus kSlackBytes), so
// no allocation is driven by a size the frame declares but cannot back; a decoded map goes
// through ParseActionChunk() (InputError or a chunk) and ValidateActions() (Error or nothing).
// Anything else (another exception, a crash, a sanitizer report) is a finding. A decoded value
// must also survive a round trip: encoding it and decoding the encoding gives the same bytes
// when encoded again (bytes, not values, so that NaN compares equal to itself).
#include <sanitizer/allocator_interface.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "axisbench/core/error.hpp"
#include "axisbench/policy/codec.hpp"
#include "axisbench/policy/policy.hpp"

namespace {

using axisbench::Error;
using axisbench::InputError;
namespace policy = axisbench::policy;

// A decoded message holds, per byte of its frame, at most one msgpack object (24 bytes in
// msgpack's zone) and one Value in a map node or array; allocator rounding and vector growth
// come on top. Measured: 123 bytes per input byte for a 60000-element array of nils (the
// worst found), at most 39 over 200000 fuzzed inputs; the nested forged seed of the corpus
// held 1026 per byte before Decode() checked the structure first, 0.2 after.
constexpr int64_t kMaxBytesPerInputByte = 192;
constexpr int64_t kSlackBytes = int64_t{64} << 10;

// Bytes allocated and not yet freed while `tracking`, and their peak (sanitizer hooks).
bool tracking = false;
int64_t live_bytes = 0, peak_bytes = 0;
void OnMalloc(const volatile void*, size_t size) {
  if (!tracking) return;
  live_bytes += static_cast<int64_t>(size);
  peak_bytes = std::max(peak_bytes, live_bytes);
}
void OnFree(const volatile void* p) {
  if (tracking) live_bytes -= static_cast<int64_t>(__sanitizer_get_allocated_size(p));
}

[[noreturn]] void Finding(const char* what) {
  std::fprintf(stderr, "codec_fuzz: %s\n", what);
  std::abort();
}

void CheckRoundTrip(const policy::Value& v) {
  // Encoders reused as the client reuses its own (a fresh one reserves 1 MiB).
  static policy::Encoder first, second;
  const std::span<const uint8_t> once = first.Encode(v, "fuzz");
  const std::span<const uint8_t> twice = second.Encode(policy::Decode(once, "fuzz"), "fuzz");
  if (!std::equal(once.begin(), once.end(), twice.begin(), twice.end())) {
    Finding("encode(decode(encode(v))) differs from encode(v)");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (__sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree) == 0) {
    Finding("cannot install the allocation hooks");
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  policy::DecodeLimits limits;
  limits.max_message_bytes = size_t{1} << 20;
  policy::Value v;
  bool decoded = false;
  live_bytes = peak_bytes = 0;
  tracking = true;
  try {
    v = policy::Decode(std::span<const uint8_t>(data, size), "fuzz", limits);
    decoded = true;
  } catch (const InputError&) {
    // Refused, as it should be; what it allocated before refusing is checked below.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "codec_fuzz: Decode threw a non-InputError: %s\n", e.what());
    std::abort();
  }
  tracking = false;
  if (peak_bytes > kMaxBytesPerInputByte * static_cast<int64_t>(size) + kSlackBytes) {
    std::fprintf(stderr, "codec_fuzz: decoding %zu bytes held %lld bytes at its peak\n", size,
                 static_cast<long long>(peak_bytes));
    std::abort();
  }
  if (std::getenv("CODEC_FUZZ_REPORT") != nullptr && size >= 256) {  // to size the bound
    static double worst = 0;
    const double ratio = static_cast<double>(peak_bytes) / static_cast<double>(size);
    if (ratio > worst) {
      worst = ratio;
      std::fprintf(stderr, "codec_fuzz: %.1f bytes held per input byte (%zu bytes)\n", ratio, size);
    }
  }
  if (!decoded) return 0;
  CheckRoundTrip(v);
  if (!v.is_map()) return 0;
  try {
    const policy::ActionChunk chunk = policy::ParseActionChunk(v.AsMap(), "fuzz");
    if (chunk.actions.empty()) Finding("ParseActionChunk returned no actions");
    try {
      policy::ValidateActions(chunk, "fuzz");
    } catch (const InputError&) {
      Finding("ValidateActions threw InputError (non-finite actions are a runtime Error)");
    } catch (const Error&) {
      // NaN or infinity: recorded as the episode's error by the runner.
    }
  } catch (const InputError&) {
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "codec_fuzz: ParseActionChunk threw a non-InputError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
