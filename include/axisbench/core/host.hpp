#pragma once
// The machine a run executes on, as results record it, and the one switch that lets a user opt
// out of the harness's pinned CPU code paths.
//
// Reproducibility across machines: software whose code generation depends on the host CPU
// (Mesa llvmpipe's shader compiler in render, torch's kernels in the Python package's
// axisbench.numerics) is pinned to the AVX2 instruction set, so that a seed gives the same bytes
// on any x86-64 CPU with AVX2. AXISBENCH_NATIVE_CPU=1 leaves each library its own choice.

#include <string>

#include "axisbench/core/json.hpp"

namespace axisbench::core {

// The environment variable that turns the pins off ("1").
inline constexpr const char* kNativeCpuEnv = "AXISBENCH_NATIVE_CPU";

// True when AXISBENCH_NATIVE_CPU=1.
bool NativeCpuRequested();

// {"cpu_model": "AMD EPYC ...", "cpu_flags": ["avx2", "avx512f", ...] (the vector extensions
// of those that code generation could use), "logical_cpus": n, "harness_version": "0.1.0"}.
// Reads /proc/cpuinfo; fields it cannot read are "unknown" / empty.
Json DescribeHost();

}  // namespace axisbench::core
