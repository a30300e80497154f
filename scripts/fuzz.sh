#!/usr/bin/env bash
# Fuzzes the msgpack-numpy decoder and the reply validation (tests/fuzz/codec_fuzz.cpp) with
# libFuzzer under AddressSanitizer and UndefinedBehaviorSanitizer, built apart from the g++
# build with Debian's clang-14 (into build-fuzz/).
# Usage: scripts/fuzz.sh [RUNS]     RUNS inputs (default 1000000), seeded by tests/fuzz/corpus
#        scripts/fuzz.sh --smoke    every corpus file once, then 20000 mutated inputs of at most
#                                   4 KiB (CI, seconds)
# Fails on a crash, a sanitizer report, an unexpected exception, a decode holding more memory
# than its input can back (see codec_fuzz.cpp), an allocation over MALLOC_LIMIT_MB (default 64),
# an RSS over RSS_LIMIT_MB (default 1024) or an input slower than 10 s; libFuzzer then leaves
# the input in build-fuzz/crash-* (or leak-*, oom-*, timeout-*). FUZZ_BUILD_DIR, FUZZ_SEED.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
runs=1000000
smoke=0
max_len=65536
if [[ "${1:-}" == "--smoke" ]]; then smoke=1; runs=20000; max_len=4096; elif [[ -n "${1:-}" ]]; then runs="$1"; fi
mkdir -p "$build"
bin="$build/codec_fuzz"
sources=("$root/tests/fuzz/codec_fuzz.cpp" "$root/src/policy/codec.cpp" "$root/src/policy/value.cpp"
         "$root/src/policy/policy.cpp" "$root/src/core/error.cpp")
# Rebuild only when a source or header is newer than the binary.
if [[ ! -x "$bin" ]] || [[ -n "$(find "${sources[@]}" "$root/include/axisbench/policy" \
      "$root/include/axisbench/core/error.hpp" -newer "$bin" 2>/dev/null)" ]]; then
  echo "fuzz: building $bin"
  clang++-14 -std=c++20 -O2 -g -fno-omit-frame-pointer \
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -DMSGPACK_NO_BOOST -I"$root/include" -I/usr/include/eigen3 "${sources[@]}" -o "$bin"
fi
corpus="$root/tests/fuzz/corpus"
work="$(mktemp -d)"  # $work/corpus: libFuzzer adds what it finds to its first corpus folder
trap 'rm -rf "$work"' EXIT
limits=(-rss_limit_mb="${RSS_LIMIT_MB:-1024}" -malloc_limit_mb="${MALLOC_LIMIT_MB:-64}"
        -timeout=10 -artifact_prefix="$build/")
# Runs libFuzzer with the limits, its log in $work/fuzz.log; on a finding, shows the log's end.
fuzz() {
  local rc=0
  "$bin" "${limits[@]}" "$@" > "$work/fuzz.log" 2>&1 || rc=$?
  grep -E "^(#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb|Done [0-9]+ runs)" \
    "$work/fuzz.log" || true
  if (( rc != 0 )); then
    tail -n 40 "$work/fuzz.log"
    echo "fuzz: FAILED (libFuzzer exit $rc); the input is left in $build (crash-*, oom-*, ...)"
    exit 1
  fi
}
if (( smoke )); then
  echo "fuzz: each of $(ls "$corpus" | wc -l) seeds in tests/fuzz/corpus once"
  fuzz "$corpus"/*
fi
echo "fuzz: $runs inputs, seeded by tests/fuzz/corpus"
mkdir -p "$work/corpus"
fuzz -runs="$runs" -max_len="$max_len" -seed="${FUZZ_SEED:-1}" -print_final_stats=1 "$work/corpus" "$corpus"
echo "fuzz: passed ($runs inputs: no crash, sanitizer report, leak, or allocation over the limits)"
