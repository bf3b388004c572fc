#!/usr/bin/env bash
# Builds the libFuzzer harnesses and runs each for a short time on its seed
# corpus (test/fuzz/corpus/NAME/). A crash, leak or sanitizer report fails.
#   FUZZ_SECONDS=20 scripts/fuzz-smoke.sh
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-20}
scripts/build.sh --fuzz
shopt -s nullglob
found=0
for bin in build-fuzz/test/fuzz/*/fuzz_*; do
  [[ -x "$bin" ]] || continue
  found=1
  name=${bin##*/fuzz_}
  work=$(mktemp -d)
  corpus=()
  [[ -d test/fuzz/corpus/$name ]] && corpus=(test/fuzz/corpus/$name)
  echo "fuzz $name for ${seconds}s"
  "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -artifact_prefix="$work/" "$work" "${corpus[@]}" \
    >"$work/log" 2>&1 || { tail -40 "$work/log"; echo "fuzz $name FAILED (artifacts in $work)"; exit 1; }
  grep -E "^(#[0-9]+ +DONE|Done )" "$work/log" | tail -1 || true
  rm -rf "$work"
done
((found)) || { echo "fuzz-smoke: no harness was built" >&2; exit 1; }
