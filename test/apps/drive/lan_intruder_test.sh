#!/usr/bin/env bash
# External control end to end, with `samara drive` and `samara log`:
#   intruder    another host on the rig's LAN publishes unsigned commands at
#               100 Hz (-30 rad/s, half stamped an hour ahead, supply on)
#               while the rig runs sim_wing.toml's schedule on its default
#               URL (ttl=0): no recorded turntable state turns backwards,
#               the supply never switches on, the schedule completes, exit 0,
#               and drive reports the foreign commands.
#   controller  examples/python/signed_controller.py with the rig's key
#               commands a rig without a schedule (external control on) and
#               the recorded turntable state follows; with another key it
#               does not.
# The intruder is a second network namespace joined by a veth pair, the
# rig's default route over that link (as on a lab PC, no multicast route on
# lo); where no namespace can be made, both run on loopback here.
# Usage: lan_intruder_test.sh intruder|controller SAMARA PYTHON PYTYPES DATASETS SOURCE_ROOT
set -euo pipefail
mode=$1 samara=$2 python=$3 pytypes=$4 datasets=$5 root=$6
export PYTHONPATH="$pytypes${PYTHONPATH:+:$PYTHONPATH}"
if ! "$python" -c 'import lcm' 2>/dev/null; then
  echo "SKIP: $python has no lcm module (scripts/install-deps.sh installs lcm==1.5.3)"
  exit 77
fi
dir=$(mktemp -d "${TMPDIR:-/tmp}/samara_lan_${mode}_XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/*.out "$dir"/*.err; do [[ -f $f ]] && { echo "--- $f"; tail -n 20 "$f"; }; done; exit 1; }

# Recorded turntable states and supply states, from `samara export`.
check_log() {  # check_log LOG MIN_RATE_OK MAX_RATE_AT_LEAST
  "$samara" export "$1" --out "$dir/csv" >"$dir/export.out" 2>&1 || fail "samara export"
  "$python" - "$dir/csv" "$2" "$3" <<'PY' || fail "recorded states"
import csv, sys
d, min_ok, max_at_least = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rates = [float(r["rate_rad_per_s"]) for r in csv.DictReader(open(f"{d}/SAMARA_TURNTABLE_STATE.csv"))]
on = [r for r in csv.DictReader(open(f"{d}/SAMARA_SUPPLY_STATE.csv")) if r["output_on"] not in ("0", "false")]
backwards = [r for r in rates if r < min_ok]
print(f"recorded {len(rates)} turntable states, {len(backwards)} below {min_ok} rad/s, "
      f"max {max(rates):.3f} rad/s; {len(on)} supply states with the output on")
ok = len(rates) > 100 and not backwards and not on and max(rates) >= max_at_least
sys.exit(0 if ok else 1)
PY
}

# Replaces the (background) shell with "$@" in a new network namespace, so
# that $! names it, whose only link (veth $2, address $3,
# default route via $4) the caller adds; $1 names the side for the log.
netns_side() {
  local side=$1 link=$2 addr=$3 peer=$4
  shift 4
  exec unshare -n bash -c '
    link=$1 addr=$2 peer=$3; shift 3
    ip link set lo up
    for _ in $(seq 200); do ip link show "$link" >/dev/null 2>&1 && break; sleep 0.05; done
    ip addr add "$addr/24" dev "$link" && ip link set "$link" up && ip route add default via "$peer" dev "$link" ||
      { echo "netns: cannot set up $link" >&2; exit 1; }
    exec "$@"' "$side" "$link" "$addr" "$peer" "$@"
}

use_netns=0
if [[ ${SAMARA_LAN_TEST_LOOPBACK:-0} != 1 ]] && command -v ip >/dev/null && unshare -n true 2>/dev/null; then
  use_netns=1
fi

if [[ $mode == intruder ]]; then
  # Its supply may switch on (the shipped wing rig's limits are 0 V), so
  # an intruder's supply command that got through would show.
  sed -e 's/^max_supply_voltage_V = 0.0 .*/max_supply_voltage_V = 3.0/' \
    -e 's/^max_supply_current_A = 0.0.*/max_supply_current_A = 1.0/' "$datasets/rigs/sim_wing.toml" >"$dir/rig.toml"
  grep -q "^max_supply_voltage_V = 3.0" "$dir/rig.toml" || fail "cannot raise the supply limits in the rig copy"
  rig_run() {  # in the rig's namespace (or here)
    "$samara" log --out "$dir/rig.lcm" --url "$url" --status-s 0 >"$dir/log.out" 2>"$dir/log.err" &
    local log=$!
    sleep 1
    local rc=0
    "$samara" drive "$dir/rig.toml" --url "$url" --time-scale 10 >"$dir/drive.out" 2>"$dir/drive.err" || rc=$?
    echo "$rc" >"$dir/drive.rc"
    kill -INT "$log"
    wait "$log" || true
  }
  export -f rig_run
  export samara dir
  if ((use_netns)); then
    echo "rig and intruder in two network namespaces joined by a veth pair"
    export url="udpm://239.255.76.67:7667?ttl=0"
    netns_side rig veth0 192.0.2.1 192.0.2.2 bash -c rig_run >"$dir/rigside.out" 2>&1 &
    rig=$!
    netns_side intruder veth1 192.0.2.2 192.0.2.1 "$python" "$root/test/apps/drive/lan_intruder.py" \
      --url "udpm://239.255.76.67:7667?ttl=1" >"$dir/intruder.out" 2>&1 &
    intruder=$!
    pids+=("$rig" "$intruder")
    # Each side must be in its namespace before the link is put there.
    own=$(readlink /proc/self/ns/net)
    for _ in $(seq 200); do
      [[ $(readlink "/proc/$rig/ns/net" 2>/dev/null) != "$own" && $(readlink "/proc/$intruder/ns/net" 2>/dev/null) != "$own" ]] && break
      sleep 0.05
    done
    ip link add name veth0 netns "$rig" type veth peer name veth1 netns "$intruder" || fail "cannot make the veth pair"
  else
    echo "no network namespace here: rig and intruder on loopback"
    export url="udpm://239.255.76.67:7861?ttl=0"
    "$python" "$root/test/apps/drive/lan_intruder.py" --url "$url" >"$dir/intruder.out" 2>&1 &
    intruder=$!
    pids+=("$intruder")
    bash -c rig_run &
    rig=$!
  fi
  wait "$rig" || true
  kill -TERM "$intruder"
  wait "$intruder" || true
  cat "$dir/intruder.out"
  [[ -f $dir/drive.rc ]] || fail "drive did not run"
  [[ $(cat "$dir/drive.rc") == 0 ]] || fail "drive exited $(cat "$dir/drive.rc")"
  grep -q "experiment complete" "$dir/drive.out" || fail "the schedule did not complete"
  line=$(grep -o "ignored [0-9]* foreign commands on SAMARA_TURNTABLE_CMD (external control is off)" "$dir/drive.err") ||
    fail "no foreign-command report"
  echo "drive: $line"
  grep -o "ignored [0-9]* foreign commands on SAMARA_SUPPLY_CMD (external control is off)" "$dir/drive.err" || true
  n=$(echo "$line" | awk '{print $2}')
  ((n > 1000)) || fail "only $n foreign commands reached the rig: the intruder was not heard"
  check_log "$dir/rig.lcm" -0.1 40.0
  echo "PASS"
  exit 0
fi

# controller: a rig without a schedule, external control on, on loopback.
"$samara" key new "$dir/rig.key" >/dev/null || fail "samara key new"
"$samara" key new "$dir/other.key" >/dev/null || fail "samara key new"
"$python" - "$datasets/rigs/sim_wing.toml" "$dir/rig.toml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
text = text[: re.search(r"^\[experiment\]", text, re.M).start()]  # no schedule: the controller commands it
text += '\n[control]\nexternal = true\nkey_file = "rig.key"\n'
open(sys.argv[2], "w").write(text)
PY
url="udpm://239.255.76.67:7862?ttl=0"
drive_with() {  # drive_with KEY NAME: drive for 6 s while the controller commands 3 rad/s
  local key=$1 name=$2
  "$samara" log --out "$dir/$name.lcm" --url "$url" --status-s 0 >"$dir/$name.log.out" 2>&1 &
  local log=$!
  sleep 0.5
  "$python" "$root/examples/python/signed_controller.py" --key "$key" --url "$url" --rate 3.0 --hz 50 \
    --duration 8 --session-timeout 20 >"$dir/$name.ctl.out" 2>&1 &
  local ctl=$!
  pids+=("$ctl")
  local rc=0
  "$samara" drive "$dir/rig.toml" --url "$url" --external-control --duration 6 >"$dir/$name.out" 2>"$dir/$name.err" ||
    rc=$?
  kill -INT "$log"
  wait "$log" || true
  wait "$ctl" || true
  cat "$dir/$name.ctl.out"
  grep "external control on SAMARA_TURNTABLE_CMD" "$dir/$name.err" || true
  [[ $rc == 0 ]] || fail "drive ($name) exited $rc"
}
drive_with "$dir/rig.key" with_key
grep -q "commanding rig 'sim_wing'" "$dir/with_key.ctl.out" || fail "the controller did not hear the session"
check_log "$dir/with_key.lcm" -0.1 2.5
drive_with "$dir/other.key" wrong_key
grep -q "refused ([0-9]* bad MAC)" "$dir/wrong_key.err" || fail "the wrong key's commands were not refused as bad MAC"
# Without the key nothing moves: the fastest state stays at rest.
"$samara" export "$dir/wrong_key.lcm" --out "$dir/csv_wrong" >/dev/null 2>&1 || fail "samara export"
"$python" - "$dir/csv_wrong" <<'PY' || fail "the rig moved without the key"
import csv, sys
rates = [float(r["rate_rad_per_s"]) for r in csv.DictReader(open(f"{sys.argv[1]}/SAMARA_TURNTABLE_STATE.csv"))]
print(f"without the key: {len(rates)} turntable states, max |rate| {max(abs(r) for r in rates):.3f} rad/s")
sys.exit(0 if len(rates) > 100 and max(abs(r) for r in rates) < 0.1 else 1)
PY
# Either opt-in alone is refused before anything moves.
rc=0; "$samara" drive "$dir/rig.toml" --url "$url" --duration 1 >"$dir/half.out" 2>&1 || rc=$?
[[ $rc == 1 ]] && grep -q -- "--external-control was not given" "$dir/half.out" || fail "rig-file opt-in alone: exit $rc"
rc=0; "$samara" drive "$datasets/rigs/sim_wing.toml" --url "$url" --external-control --duration 1 >"$dir/half2.out" 2>&1 || rc=$?
[[ $rc == 1 ]] && grep -q "no \[control\] external = true" "$dir/half2.out" || fail "command-line opt-in alone: exit $rc"
# The same for a campaign and a HIL session: refused before the output folder exists.
rc=0; "$samara" run "$datasets/plans/wing_campaign.toml" --rig "$dir/rig.toml" --out "$dir/camp" --yes \
  --time-scale 0 --no-report >"$dir/run.out" 2>&1 || rc=$?
[[ $rc == 1 && ! -e $dir/camp ]] && grep -q -- "--external-control was not given" "$dir/run.out" ||
  fail "samara run with the rig-file opt-in alone: exit $rc"
rc=0; "$samara" hil "$datasets/plans/hil_session.toml" --rig "$datasets/rigs/sim_hil.toml" --out "$dir/hil" --yes \
  --time-scale 0 --external-control >"$dir/hil.out" 2>&1 || rc=$?
[[ $rc == 1 && ! -e $dir/hil ]] && grep -q "no \[control\] external = true" "$dir/hil.out" ||
  fail "samara hil with the command-line opt-in alone: exit $rc"
chmod 644 "$dir/rig.key"
rc=0; "$samara" drive "$dir/rig.toml" --url "$url" --external-control --duration 1 >"$dir/perm.out" 2>&1 || rc=$?
[[ $rc == 1 ]] && grep -q "chmod 600" "$dir/perm.out" || fail "a key others can read: exit $rc"
rc=0; "$samara" key new "$dir/rig.key" >"$dir/keyagain.out" 2>&1 || rc=$?
[[ $rc == 1 ]] || fail "samara key new over an existing file: exit $rc"
[[ $(stat -c %a "$dir/other.key") == 600 ]] || fail "samara key new wrote mode $(stat -c %a "$dir/other.key")"
[[ $(wc -c <"$dir/other.key") == 65 ]] || fail "samara key new wrote $(wc -c <"$dir/other.key") bytes"
ln -s "$dir/nowhere" "$dir/link.key"
rc=0; "$samara" key new "$dir/link.key" >"$dir/keylink.out" 2>&1 || rc=$?
[[ $rc == 1 && ! -e $dir/nowhere ]] || fail "samara key new through a symlink: exit $rc"
echo "PASS"
