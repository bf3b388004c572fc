#!/usr/bin/env bash
# Runs every identification of the `samara` CLI on the example datasets in
# datasets/sysid/ and prints the operator's summaries, chaining the outputs
# the way a lab does (ctcq → wing, motor → prop → model prop).
#   scripts/demo-identification.sh [BUILD_DIR [OUT_DIR]]
# BUILD_DIR defaults to build/ (scripts/build.sh makes it); the JSON and CSV
# results go to OUT_DIR (default: a new temporary directory, printed).
# Exits non-zero as soon as any command fails.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
samara=$build/apps/samara/samara
if [[ ! -x "$samara" ]]; then
  echo "demo-identification: no samara binary at $samara (build first: scripts/build.sh)" >&2
  exit 1
fi
out=${2:-$(mktemp -d "${TMPDIR:-/tmp}/samara-demo-XXXXXX")}
mkdir -p "$out"
data=$root/datasets/sysid

run() {
  echo
  echo "\$ samara $*"
  "$samara" "$@"
}

run sysid ctcq --points "$data/wing/points.csv" --out "$out/coeffs.csv" --json "$out/ctcq.json"
# The coefficients just identified feed the lift/drag fit, as in the lab.
run sysid wing --coeffs "$out/coeffs.csv" --geometry "$data/wing/geometry.csv" --json "$out/wing.json"
run sysid wing --coeffs "$data/wing/coeffs.csv" --geometry "$data/wing/geometry.csv" \
  --method nelder-mead --json "$out/wing_nelder_mead.json"
run model wing --geometry "$data/wing/geometry.csv" --wing w5 --beta-deg 20 \
  --cl0 0.10 --cl1 1.70 --cd0 0.0437 --cd1 1.106 --omega 18.8 --json "$out/model_wing.json"
run sysid motor --input "$data/motor/motor.csv" --json "$out/motor.json"
run sysid tare --input "$data/tare/tare.csv" --json "$out/tare.json"
# The motor just identified drives the propeller fit.
run sysid prop --input "$data/propeller/points.csv" --motor "$out/motor.json" --radius 0.02 \
  --json "$out/prop.json"
run sysid prop --input "$data/propeller/points_with_omega.csv" --motor "$out/motor.json" \
  --radius 0.02 --json "$out/prop_with_omega.json"
run sysid prop --input "$data/propeller/database.csv" --radius 0.02 --json "$out/prop_database.json"
run model prop --prop "$out/prop.json" --u-m 2.75 --v-s 0 --json "$out/model_prop.json"

echo
echo "demo-identification: every identification succeeded; results in $out"
echo "truths the datasets were made from: $data/truth.json (and each folder's README.md)"
