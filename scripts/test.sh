#!/usr/bin/env bash
# The test command of the README, and what CI runs (.ci/run):
#   scripts/test.sh            installs dependencies, builds the clang
#                              ASan + LeakSanitizer + UBSan configuration
#                              (build-asan/: every test and every libFuzzer
#                              harness), runs every test, then gives every
#                              harness FUZZ_SECONDS (default 15) on its seeds
#   scripts/test.sh --release  the GCC release build (build/, what the demo
#                              and the benchmarks use) and every test in it
# ctest runs in a network namespace of its own (scripts/netns-run.sh: only a
# loopback, so the tests' LCM and UDP traffic meets nothing else) with
# CTEST_JOBS at once (default twice the cores: most tests wait on sockets,
# pipes and child processes, not on a CPU).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:---sanitize}
case "$mode" in
  --sanitize|--release) ;;
  *) echo "test.sh: unknown option '$mode' (use --release)" >&2; exit 2 ;;
esac
scripts/install-deps.sh
jobs=${CTEST_JOBS:-$((2 * $(nproc)))}
# Every skip is counted and named after the run (scripts/skip-summary.py):
# ctest's JUnit report has the tests it did not run or that GTEST_SKIPped,
# and GTEST_OUTPUT makes each gtest binary write its own report, which names
# a skip inside a test that ctest counted as passed.
reports=$(mktemp -d)
trap 'rm -rf "$reports"' EXIT
run_ctest() {
  local dir=$1 rc=0
  shift
  GTEST_OUTPUT="json:$reports/gtest/" scripts/netns-run.sh ctest --test-dir "$dir" \
    --output-on-failure -j "$jobs" --timeout 300 --output-junit "$reports/junit.xml" "$@" || rc=$?
  python3 scripts/skip-summary.py "$reports/junit.xml" "$reports/gtest" || true
  return "$rc"
}
if [[ "$mode" == --release ]]; then
  scripts/build.sh release
  run_ctest build
  exit
fi
scripts/build.sh --sanitize
# Leaks are failures (test/sanitizer/lsan.supp lists the few inside Debian's
# libraries); so is any UBSan report (the build does not recover).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/test/sanitizer/lsan.supp:print_suppressions=0}
run_ctest build-asan
FUZZ_SECONDS=${FUZZ_SECONDS:-15} scripts/fuzz-smoke.sh --no-build
