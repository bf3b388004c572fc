#!/usr/bin/env bash
# The main job on the simulated bench, from a fresh Debian machine (as root):
# installs the dependencies, builds, then
#   1. runs the paper's three campaigns through `samara run --time-scale 0
#      --yes`, each recorded in-process (one LCM event log per run, nothing
#      lost) and reported (DIR/report.html) at its end:
#        - the full 29-configuration wing campaign (six wings, 0-50 deg,
#          4-6 speeds, 3 repeats, 20 s windows; datasets/plans/wing_campaign.toml),
#        - the tare + propeller campaign (datasets/plans/prop_campaign.toml),
#        - the motor sweep (datasets/plans/motor_sweep.toml);
#   2. replays the three together with `samara replay` and prints every
#      identified parameter with its standard error beside the simulator's
#      truth, and the messages lost (it fails unless that is 0);
#   3. runs the HIL power session (datasets/plans/hil_session.toml on
#      datasets/rigs/sim_hil.toml) through `samara hil`: three 30 s trials
#      at 18.8 rad/s and 2.53 V, a revolving-rate sweep, the mean ± SD
#      power and the flight condition's PASS/FAIL line, and its report.
# Everything it writes goes to OUT_DIR (default ./samara-demo; ~2 GB of logs).
#   scripts/demo.sh [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mkdir -p "${1:-samara-demo}" && cd "${1:-samara-demo}" && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
samara=$root/build/apps/samara/samara
SECONDS=0

run_campaign() {  # NAME PLAN RIG
  echo "== samara run $2 --rig $3"
  # --force: a second demo into the same folder starts each campaign afresh.
  "$samara" run "$root/datasets/plans/$2" --rig "$root/datasets/rigs/$3" --out "$out/$1" \
    --time-scale 0 --yes --force 2>"$out/$1.stderr.txt" | tail -2
}
run_campaign wing wing_campaign.toml sim_wing.toml
run_campaign prop prop_campaign.toml sim_prop.toml
run_campaign motor motor_sweep.toml sim_motor.toml

echo
echo "== samara replay wing prop motor"
"$samara" replay "$out/wing" "$out/prop" "$out/motor" --out "$out/replay" \
  --json "$out/replay.json" --force | grep -v '^  .*\.lcm: '
python3 - "$out/replay.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
lost = sum(l["lost"] for l in j["logs"])
msgs = sum(l["messages"] for l in j["logs"])
print(f"\n{len(j['logs'])} logs, {msgs} messages, lost = {lost}")
if lost != 0:
    sys.exit("demo: messages were lost")
PY
echo
echo "== samara hil hil_session.toml --rig sim_hil.toml"
"$samara" hil "$root/datasets/plans/hil_session.toml" --rig "$root/datasets/rigs/sim_hil.toml" \
  --out "$out/hil" --time-scale 0 --yes --force --json "$out/hil.json" 2>"$out/hil.stderr.txt" |
  grep -v '^  trial '
echo
echo "reports: $out/wing/report.html $out/prop/report.html $out/motor/report.html"
echo "         $out/replay/report.html (all three), JSON $out/replay.json"
echo "         $out/hil/report.html (HIL power session), JSON $out/hil.json"
echo "demo finished in ${SECONDS} s (after the build); results in $out"
