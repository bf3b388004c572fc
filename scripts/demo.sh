#!/usr/bin/env bash
# The main job on the simulated bench, from a fresh Debian machine (as root):
# installs the dependencies, builds, then
#   1. records a wing test on the simulated bench: `samara log` listens while
#      `samara drive datasets/rigs/sim_wing.toml` runs its schedule (rest and
#      bias, five speeds 2π–14π rad/s with settle and 20 s measurement
#      windows, spin-down, rest) faster than real time;
#   2. exports the log to one CSV per channel;
#   3. reduces the measurement windows to operating points and identifies
#      C_T and C_Q, side by side with the model's prediction for the
#      simulator's truth;
#   4. runs every identification on the example datasets (datasets/sysid).
# Everything it writes goes to OUT_DIR (default ./samara-demo).
#   scripts/demo.sh [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mkdir -p "${1:-samara-demo}" && cd "${1:-samara-demo}" && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
samara=$root/build/apps/samara/samara
rig=$root/datasets/rigs/sim_wing.toml
# Host-only multicast (ttl=0) on a port of its own, so the demo never
# reaches the network nor mixes with a real rig on the default port.
url="udpm://239.255.76.67:7675?ttl=0"

echo "== 1. simulated wing test: samara log + samara drive $rig"
rm -f "$out/wing_run.lcm"
"$samara" log --out "$out/wing_run.lcm" --url "$url" --rig "$rig" --status-s 60 \
  >"$out/log_summary.txt" 2>"$out/log_stderr.txt" &
logger=$!
trap 'kill -INT $logger 2>/dev/null || true' EXIT
sleep 0.5
"$samara" drive "$rig" --url "$url" --time-scale 0
sleep 0.5
kill -INT "$logger"
wait "$logger"
trap - EXIT
cat "$out/log_summary.txt"

echo
echo "== 2. samara export"
rm -rf "$out/wing_run_csv"
"$samara" export "$out/wing_run.lcm" --out "$out/wing_run_csv"

echo
echo "== 3. samara reduce + samara sysid ctcq"
"$samara" reduce "$out/wing_run.lcm" --out "$out/wing_points.csv" --json "$out/wing_points.json"
"$samara" sysid ctcq --points "$out/wing_points.csv" --out "$out/wing_coeffs.csv" \
  --json "$out/wing_ctcq.json"
# The truth the simulator ran on: the rig file's wing, pitch and
# coefficients through the same forward model.
python3 - "$rig" "$out/sim_wing_geometry.csv" <<'PY'
import sys, tomllib
rig = tomllib.load(open(sys.argv[1], "rb"))
w = rig["sim"]["wing"]
with open(sys.argv[2], "w") as f:
    f.write("wing,r,chord\n")
    for r, c in zip(w["r_m"], w["chord_m"]):
        f.write(f"{w['name']},{r},{c}\n")
PY
sim_args=$(python3 - "$rig" <<'PY'
import sys, tomllib
s = tomllib.load(open(sys.argv[1], "rb"))["sim"]
print(f"--wing {s['wing']['name']} --beta-deg {s['wing']['beta_deg']} --cl0 {s['C_L0']} "
      f"--cl1 {s['C_L1']} --cd0 {s['C_D0']} --cd1 {s['C_D1']} --rho {s['rho']}")
PY
)
echo
echo "truth of the simulated bench (samara model wing on the rig file's wing):"
# shellcheck disable=SC2086
"$samara" model wing --geometry "$out/sim_wing_geometry.csv" $sim_args | head -4

echo
echo "== 4. every identification on the example datasets"
"$root/scripts/demo-identification.sh" "$root/build" "$out/identification"
echo
echo "demo finished; results in $out"
