#!/usr/bin/env bash
# Runs a command while every core is busy: one bounded busy loop per core (nice 0, the same
# priority as the command), stopped when the command ends or after --seconds, whichever is first.
# For finding the tests that depend on the host's speed (a test must judge in the emulated or
# device time base, or say which real-time pace it needs and skip itself when it is not kept).
#   tests/tools/with_load.sh [--loaders N] [--seconds S] -- COMMAND...
# Exit code: the command's.
set -euo pipefail
loaders=$(nproc)
seconds=3600
while [ $# -gt 0 ]; do
  case "$1" in
    --loaders) loaders=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --) shift; break ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "usage: $0 [--loaders N] [--seconds S] -- COMMAND..." >&2; exit 2; }
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT INT TERM
for _ in $(seq 1 "$loaders"); do
  timeout "$seconds" bash -c 'while :; do :; done' &
  pids+=($!)
done
echo "with_load: $loaders busy loop(s) for at most $seconds s" >&2
set +e
"$@"
rc=$?
set -e
exit $rc
