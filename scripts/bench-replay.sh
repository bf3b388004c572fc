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
best() {  # "wall cpu": the least wall and CPU (user + sys) time of 5 runs of "$@", s
  python3 - "$@" <<'PY'
import resource, subprocess, sys, time
wall, cpu = [], []
for _ in range(5):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    s = time.perf_counter()
    subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall.append(time.perf_counter() - s)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
print(f"{min(wall):.4f} {min(cpu):.4f}")
PY
}
out=$(mktemp -d)
read -r w_cat c_cat < <(best sh -c 'cat "$@" >/dev/null' cat "${logs[@]}")
read -r w_rep c_rep < <(best "$samara" replay "$dir" --out "$out/r" --force --no-figures)
read -r w_rep1 c_rep1 < <(best "$samara" replay "$dir" --out "$out/r" --force --no-figures --jobs 1)
mb=$(python3 -c "print(f'{$bytes/1e6:.1f}')")
echo "campaign $dir: ${#logs[@]} logs, $mb MB, from the page cache; load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "  (wall and CPU time, the least of 5 runs; on a shared machine CPU time is the steadier)"
python3 - "$bytes" "$w_cat" "$c_cat" "$w_rep" "$c_rep" "$w_rep1" "$c_rep1" <<'PY'
import sys
b = int(sys.argv[1])
wc, cc, wr, cr, wr1, cr1 = map(float, sys.argv[2:])
def line(name, w, c):
    extra = "" if name.startswith("cat") else f"  {wc/w*100:5.1f} % of cat's speed (wall), {cc/c*100:5.1f} % (CPU)"
    print(f"  {name:30s} {w*1e3:8.1f} ms wall {c*1e3:8.1f} ms CPU  {b/w/1e9:5.2f} GB/s{extra}")
line("cat > /dev/null", wc, cc)
line("samara replay (jobs = cores)", wr, cr)
line("samara replay --jobs 1", wr1, cr1)
PY
py=${PYTHON:-python3}
if "$py" -c "import lcm" 2>/dev/null; then
  lcm_gen=$(grep -m1 '^LCM_GEN_EXECUTABLE:' "$build/CMakeCache.txt" | cut -d= -f2)
  "$lcm_gen" --python --ppath "$out/gen" lcmtypes/force_torque_t.lcm >/dev/null
  read -r w_py c_py < <(best "$py" test/benchmarks/replay/python_decode.py "$out/gen" "${logs[@]}")
  python3 - "$w_py" "$c_py" "$w_rep" "$c_rep" <<'PY'
import sys
wp, cp, wr, cr = map(float, sys.argv[1:])
print(f"  {'Python lcm.EventLog loop':30s} {wp*1e3:8.1f} ms wall {cp*1e3:8.1f} ms CPU  "
      f"(decodes only SAMARA_FT); samara replay {wp/wr:.0f}x faster (wall), {cp/cr:.0f}x (CPU)")
PY
else
  echo "  Python comparison skipped: $py has no lcm module (set PYTHON to an interpreter with python3-lcm)"
fi
rm -rf "$out"
