#!/usr/bin/env bash
# Dashboard benchmark (not part of ctest): `samara dashboard` with stream
# clients under 9k msg/s (7 kHz F/T + 1 kHz turntable + 1 kHz power), then
# under `samara drive sim_wing.toml --time-scale 10`; prints CPU, losses,
# event rates and memory. Loopback multicast only (ttl=0), in a private
# network namespace where the machine allows one.
#   scripts/bench-dashboard.sh [--duration-s 30] [--clients 4] [--mode all|stream|sim]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target bench_dashboard samara
exec scripts/netns-run.sh "$build/test/benchmarks/dashboard/bench_dashboard" "$@"
