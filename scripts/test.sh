#!/usr/bin/env bash
# The test command of the README: installs dependencies, builds, runs ctest
# in a network namespace of its own (scripts/netns-run.sh: a private
# loopback, so the tests' LCM and UDP traffic meets nothing else).
#   scripts/test.sh              release build and every test
#   scripts/test.sh --sanitize   the same tests in the clang ASan+LSan+UBSan
#                                build (build-asan/, which also holds the
#                                fuzzers: scripts/fuzz-smoke.sh runs them)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh "${1:-release}"
dir=build
[[ "${1:-}" == "--sanitize" ]] && dir=build-asan
# Leaks are failures; so is any UBSan report (the build does not recover).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
scripts/netns-run.sh ctest --test-dir "$dir" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 300
