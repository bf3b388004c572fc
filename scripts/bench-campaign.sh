#!/usr/bin/env bash
# Campaign throughput benchmark (not part of ctest): the full 29-configuration
# simulated wing campaign, and the tare, motor and propeller campaigns,
# through `samara run --time-scale 0`; target ≥ 100× bench time, 0 lost.
#   scripts/bench-campaign.sh [--only wing|tare|motor|prop] [--keep] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target bench_campaign samara
exec "$build/test/benchmarks/campaign/bench_campaign" "$@"
