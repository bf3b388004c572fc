#!/usr/bin/env bash
# Fuzz campaigns with every libFuzzer harness of the sanitizer build
# (scripts/build.sh --fuzz: clang, ASan + LeakSanitizer + UBSan).
#
#   scripts/fuzz.sh [options] [HARNESS...]       (default: every harness)
#     -t, --time S        seconds per harness (default 600)
#     -j, --jobs N        harnesses run at once (default 2)
#     -o, --out DIR       campaign folder, kept between campaigns (default
#                         $SAMARA_FUZZ_DIR, else ~/.cache/samara-fuzz): grown
#                         corpora in DIR/corpus/NAME, findings in
#                         DIR/findings/NAME, logs in DIR/logs, the summary in
#                         DIR/summary.md
#     --seeds-only        start from the seed corpora in a scratch folder and
#                         keep nothing but the summary on stdout (CI's budget)
#     --merge             afterwards, add to test/fuzz/corpus/NAME/ the inputs of
#                         the grown corpus that bring new coverage (libFuzzer
#                         -merge=1), only inputs of at most --merge-max-bytes
#     --merge-max-bytes B default 2048
#     --timeout S         one input running longer is a finding (default 10)
#     --no-build          use build-asan/ as it is
#     --list              print the harness names and exit
#
# Seeds are test/fuzz/corpus/NAME/ (every harness must have some). Exit 0
# when every harness ran its time without a finding (crash, leak, sanitizer
# report, failed invariant, timeout, out of memory); 1 otherwise, with the
# input that did it under findings/NAME/ and the command that replays it.
# Runs in a network namespace of its own (scripts/netns-run.sh): the
# dashboard harness serves HTTP on 127.0.0.1.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ "${SAMARA_IN_NETNS:-0}" != 1 ]]; then
  exec "$root/scripts/netns-run.sh" "$root/scripts/fuzz.sh" "$@"
fi
cd "$root"

seconds=600
jobs=2
out=${SAMARA_FUZZ_DIR:-${HOME:-/tmp}/.cache/samara-fuzz}
seeds_only=0
merge=0
merge_max=2048
timeout=10
build=1
list=0
names=()
usage() { sed -n '4,22p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while (($#)); do
  case "$1" in
    -t|--time) seconds=$2; shift 2 ;;
    -j|--jobs) jobs=$2; shift 2 ;;
    -o|--out) out=$2; shift 2 ;;
    --seeds-only) seeds_only=1; shift ;;
    --merge) merge=1; shift ;;
    --merge-max-bytes) merge_max=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --list) list=1; shift ;;
    -h|--help) usage ;;
    -*) echo "fuzz.sh: unknown option '$1'" >&2; usage ;;
    *) names+=("$1"); shift ;;
  esac
done
for n in "$seconds" "$jobs" "$merge_max" "$timeout"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: '$n' is not a positive integer" >&2; exit 2; }
done
((seeds_only && merge)) && { echo "fuzz.sh: --merge needs a kept campaign (not --seeds-only)" >&2; exit 2; }

((build)) && scripts/build.sh --fuzz
declare -A bin_of=()
while IFS= read -r bin; do
  name=${bin##*/fuzz_}
  bin_of[$name]=$bin
done < <(find build-asan/test -type f -name 'fuzz_*' -perm -u+x 2>/dev/null | sort)
((${#bin_of[@]})) || { echo "fuzz.sh: no harness in build-asan/ (scripts/build.sh --fuzz)" >&2; exit 1; }
mapfile -t all < <(printf '%s\n' "${!bin_of[@]}" | sort)
if ((list)); then printf '%s\n' "${all[@]}"; exit 0; fi
((${#names[@]})) || names=("${all[@]}")
for name in "${names[@]}"; do
  [[ -n "${bin_of[$name]:-}" ]] || { echo "fuzz.sh: no harness '$name' (have: ${all[*]})" >&2; exit 2; }
  compgen -G "test/fuzz/corpus/$name/*" >/dev/null ||
    { echo "fuzz.sh: harness '$name' has no seed corpus in test/fuzz/corpus/$name/" >&2; exit 1; }
done

if ((seeds_only)); then
  out=$(mktemp -d "${TMPDIR:-/tmp}/samara-fuzz-XXXXXX")
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out/corpus" "$out/findings" "$out/logs"
out=$(cd "$out" && pwd)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

run_one() {
  local name=$1 bin=${bin_of[$1]}
  local corpus=$out/corpus/$name findings=$out/findings/$name log=$out/logs/$name.log
  mkdir -p "$corpus" "$findings"
  local extra=()
  [[ -f test/fuzz/dict/$name.dict ]] && extra+=(-dict="test/fuzz/dict/$name.dict")
  ((seeds_only)) || extra+=(-use_value_profile=1)
  # New inputs go to the first folder (the kept corpus); the seeds are read.
  "$bin" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "${extra[@]}" "$corpus" "test/fuzz/corpus/$name" >"$log" 2>&1
}

# Two (or --jobs) at a time; a progress line with the campaign's ETA.
total=${#names[@]}
started=0
finished=0
declare -A rc_of=() pid_name=()
t0=$(date +%s)
eta() {
  local left=$((total - finished)) slots
  slots=$(((left + jobs - 1) / jobs))
  printf '%s' "$(date -d "@$(($(date +%s) + slots * seconds))" +%H:%M)"
}
reap() {
  local pid rc=0 name
  wait -n -p pid || rc=$?
  name=${pid_name[$pid]}
  rc_of[$name]=$rc
  unset "pid_name[$pid]"
  finished=$((finished + 1))
  echo "fuzz: $name $( ((rc == 0)) && echo clean || echo "FAILED (exit $rc)"); $finished of $total done, campaign ends about $(eta)"
}
echo "fuzz: $total harnesses, ${seconds} s each, $jobs at a time; ends about $(eta)"
for name in "${names[@]}"; do
  while ((${#pid_name[@]} >= jobs)); do
    reap
  done
  run_one "$name" &
  pid_name[$!]=$name
  started=$((started + 1))
  echo "fuzz: [$started/$total] $name started"
done
while ((${#pid_name[@]})); do reap; done

# Summary: runs, coverage (edges, features), corpus, findings per harness.
summary=$out/summary.md
failed=0
{
  echo "# Fuzz campaign $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
  echo
  echo "${seconds} s per harness, $jobs at a time, $(( $(date +%s) - t0 )) s in all; seeds-only: $((seeds_only ? 1 : 0))."
  echo
  echo "| harness | runs | runs/s | coverage (edges) | features | corpus (inputs) | findings |"
  echo "|---|---:|---:|---:|---:|---:|---|"
} >"$summary"
for name in "${names[@]}"; do
  log=$out/logs/$name.log
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [[ -n "$runs" ]] || runs=$( (grep -oE '^#[0-9]+' "$log" || true) | tail -1 | tr -d '#')
  cov=$( (grep -oE 'cov: [0-9]+' "$log" || true) | tail -1 | cut -d' ' -f2)
  ft=$( (grep -oE 'ft: [0-9]+' "$log" || true) | tail -1 | cut -d' ' -f2)
  corpus=$(find "$out/corpus/$name" -type f | wc -l)
  mapfile -t found < <(find "$out/findings/$name" -type f \
    \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'slow-unit-*' \) | sort)
  what=none
  if ((${#found[@]})) || [[ "${rc_of[$name]}" != 0 ]]; then
    failed=1
    reason=$(grep -m1 -oE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer): [^ ]+( [^ ]+)?|FUZZ_CHECK failed: .*|runtime error: .*' "$log" || true)
    what="**${reason:-exit ${rc_of[$name]}}** (${#found[@]} input(s): ${found[*]##*/})"
  fi
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$name" "${runs:-0}" "$(( ${runs:-0} / seconds ))" \
    "${cov:-?}" "${ft:-?}" "$corpus" "$what" >>"$summary"
done
if ((failed)); then
  {
    echo
    echo "Replay a finding: ASAN_OPTIONS=detect_leaks=1 build-asan/test/fuzz/<dir>/fuzz_NAME FILE"
    ((seeds_only)) || echo "(findings in $out/findings/NAME/, logs in $out/logs/)"
  } >>"$summary"
  if ((seeds_only)); then
    for name in "${names[@]}"; do
      [[ "${rc_of[$name]}" == 0 ]] && continue
      echo "---- $name: last lines of its log"
      tail -40 "$out/logs/$name.log"
      for f in "$out/findings/$name"/*; do
        [[ -f "$f" ]] || continue
        echo "---- $name: ${f##*/} (base64)"
        base64 -w 76 "$f" | head -40
      done
    done >&2
  fi
fi

if ((merge)); then
  echo >>"$summary"
  echo "Merged into test/fuzz/corpus/ (inputs of at most $merge_max bytes with new coverage):" >>"$summary"
  for name in "${names[@]}"; do
    small=$out/merge/$name
    rm -rf "$small"
    mkdir -p "$small"
    find "$out/corpus/$name" -type f -size -"$((merge_max + 1))"c -exec cp -t "$small" {} +
    before=$(find "test/fuzz/corpus/$name" -type f | wc -l)
    "${bin_of[$name]}" -merge=1 -timeout="$timeout" -rss_limit_mb=2048 \
      "test/fuzz/corpus/$name" "$small" >"$out/logs/$name.merge.log" 2>&1 ||
      { echo "fuzz.sh: merging $name failed (see $out/logs/$name.merge.log)" >&2; failed=1; }
    after=$(find "test/fuzz/corpus/$name" -type f | wc -l)
    echo "- $name: $((after - before)) new (of $(find "$small" -type f | wc -l) small inputs)" >>"$summary"
  done
fi
cat "$summary"
((seeds_only)) || echo "fuzz: summary in $summary"
exit "$failed"
