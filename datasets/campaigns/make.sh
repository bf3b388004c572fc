#!/usr/bin/env bash
# Regenerates the recorded simulated campaigns of datasets/campaigns/ from
# each folder's plan.toml and rig.toml (same seed, same logs: a simulated
# campaign recorded in-process is bit-identical run to run):
#   datasets/campaigns/make.sh [BUILD_DIR]
# Each folder keeps its plan.toml, rig.toml and README.md; its logs
# (xz-compressed) and campaign.json are replaced.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
samara=$(cd "${1:-$here/../../build}" && pwd)/apps/samara/samara
# Paths relative to the repository: the logs and campaign.json record them.
cd "$here/../.."
for name in wing_w3 tare_prop motor_sweep; do
  tmp=$(mktemp -d)
  "$samara" run "datasets/campaigns/$name/plan.toml" --rig "datasets/campaigns/$name/rig.toml" \
    --out "$tmp/out" \
    --time-scale 0 --yes --no-report
  rm -f "$here/$name"/*.lcm.xz "$here/$name/campaign.json"
  # Compressed for the repository (xz: the load cell's noise is most of a
  # log); samara replay reads NAME.lcm.xz where campaign.json lists NAME.lcm.
  xz -9e "$tmp/out"/*.lcm
  mv "$tmp/out"/*.lcm.xz "$tmp/out/campaign.json" "$here/$name/"
  rm -rf "$tmp"
done
du -sh "$here"
