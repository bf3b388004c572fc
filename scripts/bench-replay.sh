#!/usr/bin/env bash
# Replay speed benchmarks (not part of ctest):
#   scripts/bench-replay.sh [LOG] [--benchmark_filter=...]
#       reading and reducing one log (bench_replay, Google Benchmark) against
#       the raw read of the same file from the page cache; without LOG it
#       writes the demo's 17 MB sim_wing log in /tmp.
#   scripts/bench-replay.sh --campaign [DIR]
#       `samara replay` of a whole recorded campaign (default: the propeller
#       campaign, recorded once into /tmp) against `cat` of its logs and a
#       Python lcm.EventLog loop that only decodes the load-cell messages
#       (PYTHON, default the interpreter on PATH; skipped with a message
#       when it has no `lcm` module).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
if [[ "${1:-}" != "--campaign" ]]; then
  cmake --build "$build" -j2 --target bench_replay
  exec "$build/test/benchmarks/replay/bench_replay" "$@"
fi
cmake --build "$build" -j2 --target samara >/dev/null
samara=$build/apps/samara/samara
dir=${2:-}
if [[ -z "$dir" ]]; then
  dir=/tmp/samara-bench-replay-prop
  [[ -f "$dir/campaign.json" ]] || "$samara" run datasets/plans/prop_campaign.toml \
    --rig datasets/rigs/sim_prop.toml --out "$dir" --time-scale 0 --yes --no-report >/dev/null 2>&1
fi
logs=("$dir"/*.lcm)
bytes=$(cat "${logs[@]}" | wc -c)
cat "${logs[@]}" >/dev/null  # into the page cache
best() {  # best wall time of 5 runs of "$@", s
  python3 - "$@" <<'PY'
import subprocess, sys, time
t = []
for _ in range(5):
    s = time.perf_counter()
    subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t.append(time.perf_counter() - s)
print(f"{min(t):.4f}")
PY
}
out=$(mktemp -d)
t_cat=$(best sh -c 'cat "$@" >/dev/null' cat "${logs[@]}")
t_replay=$(best "$samara" replay "$dir" --out "$out/r" --force --no-figures)
t_replay1=$(best "$samara" replay "$dir" --out "$out/r" --force --no-figures --jobs 1)
mb=$(python3 -c "print(f'{$bytes/1e6:.1f}')")
echo "campaign $dir: ${#logs[@]} logs, $mb MB"
python3 - "$bytes" "$t_cat" "$t_replay" "$t_replay1" <<'PY'
import sys
b, cat, rep, rep1 = int(sys.argv[1]), *map(float, sys.argv[2:])
print(f"  cat > /dev/null          {cat*1e3:8.1f} ms  {b/cat/1e9:6.2f} GB/s")
print(f"  samara replay (jobs = cores) {rep*1e3:8.1f} ms  {b/rep/1e9:6.2f} GB/s  {cat/rep*100:5.1f} % of cat")
print(f"  samara replay --jobs 1   {rep1*1e3:8.1f} ms  {b/rep1/1e9:6.2f} GB/s  {cat/rep1*100:5.1f} % of cat")
PY
py=${PYTHON:-python3}
if "$py" -c "import lcm" 2>/dev/null; then
  lcm_gen=$(grep -m1 '^LCM_GEN_EXECUTABLE:' "$build/CMakeCache.txt" | cut -d= -f2)
  "$lcm_gen" --python --ppath "$out/gen" lcmtypes/force_torque_t.lcm >/dev/null
  read -r events decoded secs < <("$py" test/benchmarks/replay/python_decode.py "$out/gen" "${logs[@]}")
  python3 - "$secs" "$t_replay" "$events" "$decoded" <<'PY'
import sys
py, rep = float(sys.argv[1]), float(sys.argv[2])
print(f"  Python lcm.EventLog loop {py*1e3:8.1f} ms  ({sys.argv[3]} events, {sys.argv[4]} SAMARA_FT decoded); "
      f"samara replay is {py/rep:.0f}x faster")
PY
else
  echo "  Python comparison skipped: $py has no lcm module (set PYTHON to an interpreter with python3-lcm)"
fi
rm -rf "$out"
