#!/usr/bin/env bash
# The screenshots of docs/report.md and the README, taken by the same headless Chromium as the
# browser test: the report of the README's main job (mandala level 2, 120 frames), at the
# frame two thirds in, and the page of the smoke sweep.
#   usage: scripts/report_screenshots.sh [BUILD_DIR] [OUT_DIR]   (defaults: build, docs/images)
set -euo pipefail
SRC=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$SRC/build}
OUT=${2:-$SRC/docs/images}
B=$BUILD/bin/sdslam
WORK=$(mktemp -d /tmp/sdslam_screenshots.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$OUT"
"$B" simulate --scene mandala --level 2 --frames 120 --out "$WORK/mandala2" --quiet >/dev/null
"$B" run --sequence "$WORK/mandala2" --sequential --out "$WORK/run" --quiet
"$B" evaluate --run "$WORK/run" --sequence "$WORK/mandala2" --quiet >/dev/null
"$B" report --run "$WORK/run" --sequence "$WORK/mandala2" --quiet
/usr/bin/python3 "$SRC/tests/report/browser_check.py" "$WORK/run/report.html" \
  --frames-eval "$WORK/run/frames_eval.csv" --screenshot "$OUT/report_run.png"
"$B" sweep --config "$SRC/experiments/configs/smoke.yaml" --out "$WORK/sweep" --quiet >/dev/null
"$B" report --sweep "$WORK/sweep" --quiet
/usr/bin/python3 "$SRC/tests/report/browser_check.py" "$WORK/sweep/report.html" --sweep \
  --screenshot "$OUT/report_sweep.png"
echo "wrote $OUT/report_run.png and $OUT/report_sweep.png"
