#!/usr/bin/env bash
# `samara design` timing (not part of ctest): the whole process on the
# paper's settings, several runs, min/median/max wall time (target ≤ 2 s).
#   scripts/bench-design.sh [--runs 5] [--report]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target bench_design samara
exec "$build/test/benchmarks/design/bench_design" "$@"
