#!/usr/bin/env bash
# Runs every performance measurement of docs/performance.md and prints one Markdown table.
#
#   tests/tools/bench.sh [BUILD_DIR]        (default build/bench)
#
# BUILD_DIR must hold rig_bench (BUILD_BENCHMARKS=ON) and rig/rig, e.g.
#   cmake --preset bench && cmake --build --preset bench && tests/tools/bench.sh
# Measures: the Google Benchmark suites (estimators, sim rig, protocol codecs, firmware emulator),
# a campaign's runs per second with --jobs 1 and 2, and the peak memory (RSS) of a run and of a
# replay against the length of the recording. Times are CPU and wall as measured; on a loaded
# machine only the CPU times mean anything (the load average is printed with the table).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/bench}
rig=$build/rig/rig
[ -x "$build/rig_bench" ] || { echo "no $build/rig_bench: configure with -DBUILD_BENCHMARKS=ON" >&2; exit 2; }
[ -x "$rig" ] || { echo "no $rig" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
timed() {  # timed OUT_FILE CMD...: wall, user, sys, peak RSS (KiB) of CMD into OUT_FILE
  local out=$1; shift
  /usr/bin/time -f "%e %U %S %M" -o "$out" "$@" > /dev/null
}

echo "# Performance on $(uname -n), $(nproc) cores of $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(date -u +%Y-%m-%dT%H:%MZ)"
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "## Benchmarks (rig_bench; rate counters are per CPU second)"
echo
"$build/rig_bench" --benchmark_format=console --benchmark_color=false --benchmark_min_time=${RIG_BENCH_MIN_TIME:-0.5} 2>/dev/null > "$work/bench.txt"
# console rows: name, wall time + unit, CPU time + unit, iterations, then counters as k=v
awk '/^BM_/ {
    rates = ""
    for (i = 7; i <= NF; i++) rates = rates $i " "
    printf "| %s | %s %s | %s %s | %s|\n", $1, $4, $5, $2, $3, rates
  }' "$work/bench.txt" | { echo "| benchmark | CPU time | wall time | counters |"; echo "|---|---|---|---|"; cat; }

echo
echo "## Campaign scaling (thesis pack, ${RIG_BENCH_REPS:=4} repetitions, --no-series)"
echo
echo "| jobs | runs | wall s | CPU s (user + sys) | runs per wall s | runs per CPU s |"
echo "|---|---|---|---|---|---|"
for j in 1 2; do
  timed "$work/c$j" "$rig" campaign scenarios/thesis/*.yaml -n "$RIG_BENCH_REPS" -j "$j" -o "$work/campaign$j" --no-db --no-series -q
  read -r wall user sys _ < "$work/c$j"
  runs=$(( $(ls scenarios/thesis/*.yaml | wc -l) * RIG_BENCH_REPS ))
  awk -v j="$j" -v n="$runs" -v w="$wall" -v u="$user" -v s="$sys" \
    'BEGIN { printf "| %d | %d | %.1f | %.1f | %.2f | %.2f |\n", j, n, w, u + s, n / w, n / (u + s) }'
done

echo
echo "## Memory against the length of the recording (peak RSS, /usr/bin/time)"
echo
# A linear-table scenario of N minutes: repeated 0.2 m moves out and back with rests, 500 Hz.
make_scenario() {
  local minutes=$1 f=$work/bench_${1}min.yaml
  {
    echo "schema_version: 1"
    echo "name: bench_${minutes}min"
    echo "site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}"
    echo "tables:"
    echo "  linear: {}"
    echo "mount: {on: linear}"
    echo "imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}"
    echo "steps:"
    echo "  - rest: {duration_s: 3}"
    local cycles=$(( minutes * 60 / 20 ))
    for ((i = 0; i < cycles; ++i)); do
      echo "  - move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: s_curve}"
      echo "  - rest: {duration_s: 7}"
      echo "  - move: {axis: x, distance_m: -0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: s_curve}"
      echo "  - rest: {duration_s: 7}"
    done
    echo "algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]"
  } > "$f"
  echo "$f"
}
echo "| what | recording | IMU samples | peak RSS MiB | wall s | CPU s |"
echo "|---|---|---|---|---|---|"
for m in 1 5 10; do
  f=$(make_scenario "$m")
  timed "$work/r$m" "$rig" run "$f" --results "$work/runs$m" --no-db
  read -r wall user sys rss < "$work/r$m"
  awk -v m="$m" -v w="$wall" -v u="$user" -v s="$sys" -v r="$rss" \
    'BEGIN { printf "| `rig run` (sim, 5 pipelines, files written) | %d min | %d | %.0f | %.1f | %.1f |\n", m, m * 60 * 500, r / 1024, w, u + s }'
done
# Replays of the public 10-minute MPU6050 log, whole and in its first quarter and half.
log=${RIG_SHARED_DATA_DIR:-../shared/data}/mpu6050_static_10min
if [ -d "$log" ]; then
  imu=$log/unmoved-with-x-pointing-forward-10min_mpu6050.csv
  mag=$log/unmoved-with-x-pointing-forward-10min_hmc5883l.csv
  total=$(($(wc -l < "$imu") - 1))
  for frac in 4 2 1; do
    n=$(( total / frac ))
    head -n $((n + 1)) "$imu" > "$work/imu_$frac.csv"
    mn=$(( ($(wc -l < "$mag") - 1) / frac ))
    head -n $((mn + 1)) "$mag" > "$work/mag_$frac.csv"
    timed "$work/p$frac" "$rig" replay --input "$work/imu_$frac.csv" --input "$work/mag_$frac.csv" \
      --format scenarios/formats/mpu6050_static_10min.yaml --out "$work/replay$frac"
    read -r wall user sys rss < "$work/p$frac"
    awk -v n="$n" -v w="$wall" -v u="$user" -v s="$sys" -v r="$rss" -v f="$frac" \
      'BEGIN { printf "| `rig replay` MPU6050 log (100 Hz, 5 pipelines) | %.1f min | %d | %.0f | %.1f | %.1f |\n", 10.9 / f, n, r / 1024, w, u + s }'
  done
fi
echo
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
