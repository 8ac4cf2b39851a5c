#!/bin/sh
# Regenerates docs/report/*.png, the screenshots docs/report.md shows: one of each kind of section
# of a `rig report`, taken by headless Chromium at 1300 px wide.
#
#   docs/report-screenshots.sh [RIG] [WORK]
#
# RIG is the rig command (default build/release/rig/rig, else build/rig/rig), WORK a scratch
# folder (default a new one under /tmp). It runs a small campaign (experiment 1, experiment 5 and
# the 6.25 Hz shaker, 10 seeds each: about a minute on 2 cores) and a replay of the OpenShoe walk
# data_inert_30.txt (needs the shared data folder, RIG_SHARED_DATA_DIR, default /work/shared/data),
# writes both reports and screenshots each section through a 1300 x 900 frame scrolled to it.
set -eu
cd "$(dirname "$0")/.."
RIG=${1:-}
if [ -z "$RIG" ]; then
  if [ -x build/release/rig/rig ]; then RIG=build/release/rig/rig; else RIG=build/rig/rig; fi
fi
WORK=${2:-$(mktemp -d /tmp/rig-report-shots.XXXXXX)}
DATA=${RIG_SHARED_DATA_DIR:-/work/shared/data}
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
OUT=docs/report
mkdir -p "$WORK" "$OUT"

"$RIG" campaign scenarios/thesis/exp1_x_plus.yaml scenarios/thesis/exp5_yaw_plus.yaml \
  scenarios/thesis/shaker_6_25hz.yaml --repetitions 10 --series-repetitions 1 \
  -o "$WORK/campaign" --no-db -q >"$WORK/campaign.log"
"$RIG" report "$WORK/campaign" --out "$WORK/campaign-report" >"$WORK/report.log"
"$RIG" replay --input "$DATA/openshoe_walks/data_inert_30.txt" \
  --format scenarios/formats/openshoe_walks.yaml --out "$WORK/replay" >"$WORK/replay.log"
"$RIG" report "$WORK/replay" --out "$WORK/replay-report" >>"$WORK/report.log"

# shot NAME REPORT ANCHOR: the report framed at 1300 x 900, scrolled to the element with id ANCHOR.
shot() {
  frame="$WORK/frame-$1.html"
  printf '<!DOCTYPE html><html><body style="margin:0"><iframe src="file://%s#%s" style="width:1300px;height:900px;border:0"></iframe></body></html>\n' \
    "$(realpath "$2")" "$3" >"$frame"
  timeout 120 "$CHROMIUM" --headless=new --disable-gpu --no-sandbox --no-first-run \
    --user-data-dir="$WORK/profile" --hide-scrollbars --window-size=1300,900 \
    --screenshot="$OUT/$1.png" "file://$frame" 2>>"$WORK/chromium.log"
  echo "$OUT/$1.png"
}
C="$WORK/campaign-report/report.html"
R="$WORK/replay-report/report.html"
first_run=$(sed -n 's/.*<h3 id="\(run-[^"]*exp1_x_plus[^"]*\)".*/\1/p' "$C" | head -n 1)
shot headline "$C" headline
shot references "$C" references
shot distributions "$C" dist-exp5_yaw_plus
shot run-errors "$C" "fig-$first_run-position-error"
shot overview "$C" overview
shot replay-path "$R" replays
shot replay-time "$R" "fig-replay-replay-heading"
