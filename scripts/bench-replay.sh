#!/usr/bin/env bash
# Replay speed benchmark (not part of ctest): reading and reducing a log
# against the raw read of the same file from the page cache. Without LOG it
# writes the demo's 17 MB sim_wing log in /tmp.
#   scripts/bench-replay.sh [LOG] [--benchmark_filter=...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target bench_replay
exec "$build/test/benchmarks/replay/bench_replay" "$@"
