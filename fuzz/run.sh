#!/usr/bin/env bash
# Runs libFuzzer harnesses for a given time each and prints one summary line
# per harness (docs/fuzzing.md):
#   fuzz/run.sh [--keep-going] SECONDS BUILD_DIR HARNESS...
# Each harness fuzzes BUILD_DIR/corpus/<harness> (what it finds is kept there,
# never in the repository), seeded from fuzz/corpus/<harness>. A violated
# contract or a sanitizer report is a crash: its input is written to
# BUILD_DIR/artifacts/<harness>-crash-*, the harness's log to
# BUILD_DIR/logs/<harness>.log. Without --keep-going the first crash ends the
# run with status 1 (CI); with it the harness is restarted for the time left
# (long runs), and the crashes are counted. FUZZ_SEED (environment) fixes
# libFuzzer's seed: one pass of SECONDS, never restarted (a restart would replay
# the same sequence), whose inputs are the same sequence on every machine, only
# how far it gets depends on the machine's speed (CI). FUZZ_RUNS also caps that
# pass at a number of inputs (the same inputs everywhere, if SECONDS suffice).
# `make fuzz` without them explores afresh each time.
# Known open findings (fuzz/findings/<harness>-open-<name>.pattern, an extended
# regex of the report line, beside its inputs <harness>-open-<name>-*; docs/fuzzing.md,
# "Open") do not fail the run: a
# crash whose first report line matches one is counted as "known" and the
# harness goes on for the time left (with a fixed seed, from seed + 1, so it does
# not replay the same inputs). Any other crash fails it.
set -euo pipefail
keep_going=0
if [[ "${1:-}" == "--keep-going" ]]; then keep_going=1; shift; fi
seconds=$1 build=$2
shift 2
src="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$build/artifacts" "$build/logs"
status=0

# Whether report (a crash's first report line) is that of a known open finding of harness $1.
known_finding() {
  local pattern
  for pattern in "$src/findings/$1-open-"*.pattern; do
    [[ -f "$pattern" ]] || continue
    if grep -qE -f "$pattern" <<<"$2"; then return 0; fi
  done
  return 1
}

for h in "$@"; do
  corpus="$build/corpus/$h" log="$build/logs/$h.log"
  mkdir -p "$corpus"
  : > "$log"
  start=$(date +%s) end=$(( $(date +%s) + seconds )) execs=0 crashes=0 known=0
  seed=${FUZZ_SEED:-}
  pass_log="$build/logs/$h.pass.log"
  while :; do
    left=$(( end - $(date +%s) ))
    (( left > 0 )) || break
    rc=0
    seeds=()
    [[ -d "$src/corpus/$h" ]] && seeds=("$src/corpus/$h")
    "$build/fuzz/$h" "$corpus" "${seeds[@]}" -max_total_time="$left" ${seed:+-seed=$seed} ${FUZZ_RUNS:+-runs=$FUZZ_RUNS} \
      -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$h-" >"$pass_log" 2>&1 || rc=$?
    cat "$pass_log" >>"$log"
    n=$( (grep 'stat::number_of_executed_units' "$log" || true) | tail -1 | awk '{print $2}')
    if [[ -z "$n" ]]; then
      echo "$h: the harness did not run (see $log)"
      status=1
      break
    fi
    execs=$(( execs + ${n:-0} ))
    sed -i 's/stat::number_of_executed_units/stat::counted_executed_units/' "$log"
    if (( rc != 0 )); then
      report=$( (grep -m1 -E 'contract violated|runtime error|ERROR: AddressSanitizer|ERROR: libFuzzer' "$pass_log" || true) )
      if known_finding "$h" "$report"; then
        known=$(( known + 1 ))
        [[ -z "$seed" ]] || seed=$(( seed + 1 ))
        continue
      fi
      crashes=$(( crashes + 1 ))
      (( keep_going )) || break
    fi
    [[ -z "${FUZZ_SEED:-}${FUZZ_RUNS:-}" ]] || break # a fixed seed or count: one pass
  done
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last") ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  printf '%-22s %6ss  executions %12d  cov %5s  ft %6s  corpus %6d files  crashes %d  known open %d\n' "$h" \
    "$(( $(date +%s) - start ))" "$execs" "${cov:--}" "${ft:--}" "$(ls "$corpus" | wc -l)" "$crashes" "$known"
  if (( crashes > 0 )); then
    status=1
  fi
  if (( crashes + known > 0 )); then
    grep -E 'contract violated|runtime error|ERROR: AddressSanitizer' "$log" | sort | uniq -c | head -5 || true
  fi
done
exit $status
