#!/usr/bin/env bash
# The README's main job and its report, made for the ctest fixture `main_job`
# (tests/CMakeLists.txt; docs/report.md, "Size and speed"):
#
#   tests/rig/main_job_report.sh RIG SOURCE_DIR OUT
#
# empties OUT, runs `rig campaign SOURCE_DIR/scenarios/thesis/*.yaml --repetitions 30
# --series-repetitions 1 --report` into OUT/campaign (no results database, no progress display)
# and prints the wall time and the sizes of the report's pages. The report is
# OUT/campaign/report/report.html.
set -euo pipefail
rig=$1 src=$2 out=${3:?an output folder}
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s%N)
"$rig" campaign "$src"/scenarios/thesis/*.yaml --repetitions 30 --series-repetitions 1 \
  -o "$out/campaign" --no-db -q --report
end=$(date +%s%N)
echo "main job and report: $(( (end - start) / 1000000 )) ms wall, load average $(cut -d' ' -f1-3 /proc/loadavg)"
ls -l "$out/campaign/report/"*.html
