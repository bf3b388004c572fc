#!/usr/bin/env bash
# Configures and builds samara-bench.
#   scripts/build.sh              release build (GCC) in build/
#   scripts/build.sh --sanitize   the clang sanitizer build in build-asan/: every
#                                 test and every libFuzzer harness, compiled once
#                                 with ASan (+LeakSanitizer) and UBSan
#   scripts/build.sh --fuzz       only the harnesses of that same build
# JOBS=N sets the parallel jobs (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-release}
jobs=${JOBS:-$(nproc)}
# ccache, when the machine has it, makes rebuilds in several checkouts cheap;
# CI runs without it.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

configure_sanitizer_build() {
  # An older build-asan/ configured with GCC cannot switch compilers in place.
  if [[ -f build-asan/CMakeCache.txt ]] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang++' build-asan/CMakeCache.txt; then
    echo "build.sh: build-asan/ was configured with another compiler; configuring it afresh" >&2
    rm -rf build-asan
  fi
  # -O1 with line tables: the usual sanitizer trade-off (stack traces with
  # lines, tests and fuzzers at a useful speed, a cheaper compile than -O2 -g).
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_C_FLAGS_DEBUG="-O1 -gline-tables-only" -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DSAMARA_FUZZ=ON -DSAMARA_TESTS=ON -DSAMARA_BENCHMARKS=OFF -DSAMARA_EMULATOR_TOOLS=OFF \
    "${launcher[@]}" >/dev/null
}

case "$mode" in
  release|"")
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
    cmake --build build -j "$jobs" ;;
  --sanitize)
    configure_sanitizer_build
    cmake --build build-asan -j "$jobs" ;;
  --fuzz)
    configure_sanitizer_build
    cmake --build build-asan -j "$jobs" --target samara_fuzzers ;;
  *) echo "build.sh: unknown mode '$mode' (use --sanitize or --fuzz)" >&2; exit 2 ;;
esac
