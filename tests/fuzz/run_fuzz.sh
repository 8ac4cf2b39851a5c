#!/usr/bin/env bash
# One fuzz run of a libFuzzer target, as ctest runs it (tests/fuzz/CMakeLists.txt):
#   run_fuzz.sh FUZZER SEED_CORPUS WORK_DIR SECONDS [extra libFuzzer flags...]
# Fuzzes (with tests/fuzz/<target>.dict when there is one) from the seed corpus and the regression inputs (tests/fuzz/regressions/<target>/) into a
# working corpus in WORK_DIR (the seeds in the source tree are never written), for SECONDS. Fails
# when libFuzzer finds a crash, a property violation, a leak, a hang (-timeout) or a blow-up of
# memory (-rss_limit_mb); the input is then WORK_DIR/crash-* (or timeout-*, oom-*). Prints the
# executions, their rate and the coverage, and appends a row for docs/reliability.md to
# $RIG_RELIABILITY_LOG when it is set (tests/support/reliability_log.h).
set -uo pipefail
fuzzer=$1 seeds=$2 work=$3 seconds=$4
shift 4
name=$(basename "$fuzzer")
target=${name#fuzz_}
regressions=$(dirname "$0")/regressions/$target
mkdir -p "$work/corpus"
dirs=("$work/corpus" "$seeds")
[ -d "$regressions" ] && dirs+=("$regressions")
dict=$(dirname "$0")/$target.dict
dict_flag=()
[ -f "$dict" ] && dict_flag=(-dict="$dict")
log="$work/last-run.log"
# -timeout: a single input may take at most 5 s (a hang); -rss_limit_mb: memory per process.
"$fuzzer" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
  -artifact_prefix="$work/" "${dict_flag[@]}" "$@" "${dirs[@]}" >"$log" 2>&1
rc=$?
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
edges=$(sed -n 's/.*Loaded [0-9]* modules *(\([0-9]*\) inline 8-bit counters).*/\1/p' "$log" | head -1)
units=$(ls "$work/corpus" | wc -l)
summary="${execs:-0} executions in ${seconds} s (${rate:-0}/s), coverage ${cov:-0} of ${edges:-?} edges, ${ft:-0} features, corpus ${units} inputs"
if [ $rc -eq 0 ]; then
  outcome="no crash, no hang, no leak: $summary"
  verdict=PASS
else
  artifact=$(ls -t "$work"/crash-* "$work"/timeout-* "$work"/oom-* "$work"/leak-* 2>/dev/null | head -1)
  outcome="FAILED (exit $rc, input ${artifact:-?}): $summary"
  verdict=FAIL
  tail -60 "$log"
fi
echo "$name: $outcome"
if [ -n "${RIG_RELIABILITY_LOG:-}" ]; then
  printf 'fuzz\t%s (libFuzzer, ASan+UBSan)\t%s\t%s\t%s\n' "$target" "${execs:-0}" "$outcome" "$verdict" >>"$RIG_RELIABILITY_LOG"
fi
[ $rc -eq 0 ]
