#!/usr/bin/env bash
# CI's fuzz budget: every libFuzzer harness of the sanitizer build for
# FUZZ_SECONDS (default 15) on its seed corpus (test/fuzz/corpus/NAME/),
# two at a time, nothing kept. A crash, leak, sanitizer report, failed
# invariant or timeout fails, with the input printed. Extra arguments go to
# scripts/fuzz.sh (e.g. harness names, --no-build).
#   FUZZ_SECONDS=15 scripts/fuzz-smoke.sh
set -euo pipefail
cd "$(dirname "$0")/.."
exec scripts/fuzz.sh --seeds-only --time "${FUZZ_SECONDS:-15}" --jobs "${FUZZ_JOBS:-2}" "$@"
