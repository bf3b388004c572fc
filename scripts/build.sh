#!/usr/bin/env bash
# Configures and builds samara-bench.
#   scripts/build.sh              release build in build/
#   scripts/build.sh --sanitize   ASan+UBSan build of the tests in build-asan/
#   scripts/build.sh --fuzz       libFuzzer harnesses (clang) in build-fuzz/
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-release}
jobs=$(nproc)
# ccache, when the machine has it, makes rebuilds in several checkouts cheap;
# CI runs without it.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
case "$mode" in
  release|"")
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
    cmake --build build -j "$jobs" ;;
  --sanitize)
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSAMARA_SANITIZE=ON -DSAMARA_EMULATOR_TOOLS=OFF \
      -DSAMARA_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="-O1" "${launcher[@]}" >/dev/null
    cmake --build build-asan -j "$jobs" ;;
  --fuzz)
    cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSAMARA_FUZZ=ON \
      -DSAMARA_TESTS=ON -DSAMARA_BENCHMARKS=OFF \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DSAMARA_EMULATOR_TOOLS=OFF "${launcher[@]}" >/dev/null
    cmake --build build-fuzz -j "$jobs" --target samara_fuzzers ;;
  *) echo "build.sh: unknown mode '$mode' (use --sanitize or --fuzz)" >&2; exit 2 ;;
esac
