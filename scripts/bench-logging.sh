#!/usr/bin/env bash
# Logger throughput benchmark (not part of ctest): sustained worst-case bench
# traffic into `samara log`, then a rate ramp with `samara log` and
# `lcm-logger` side by side. Loopback multicast only (ttl=0).
#   scripts/bench-logging.sh [--duration-s 60] [--step-s 5] [--mode all|sustained|ramp]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target bench_logging samara
exec "$build/test/benchmarks/logging/bench_logging" "$@"
