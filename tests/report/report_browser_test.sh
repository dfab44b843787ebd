#!/usr/bin/env bash
# ctest `report_browser` (label browser): `sdslam report` pages opened in headless Chromium by
# tests/report/browser_check.py: a short generated run with its ground truth (the error shown
# equals frames_eval.csv), the same run without it, and a two-cell sweep's page with its cell
# pages. Skipped (exit 77, and says why) where Chromium, ChromeDriver or python3-selenium is
# missing; fails when libjs-three is missing (the report needs it).
#   usage: report_browser_test.sh SDSLAM_BINARY SOURCE_DIR
set -euo pipefail
SDSLAM=$1
SRC=$2
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
for tool in chromium chromedriver; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIPPED: $tool not found (Debian: chromium chromium-driver; scripts/install_deps.sh installs them)"
    exit 77
  fi
done
if ! "$PY" -c "import selenium" 2>/dev/null; then
  echo "SKIPPED: python3-selenium not installed (scripts/install_deps.sh installs it)"
  exit 77
fi
WORK=$(mktemp -d /tmp/sdslam_report_test.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
"$SDSLAM" simulate --scene mandala --level 2 --frames 45 --width 320 --height 240 --seed 5 \
  --quiet --out seq
"$SDSLAM" run --sequence seq --out run --sequential --quiet
"$SDSLAM" evaluate --run run --sequence seq --quiet >/dev/null
"$SDSLAM" report --run run --sequence seq --quiet
"$PY" "$SRC/tests/report/browser_check.py" run/report.html --frames-eval run/frames_eval.csv
# Without the ground truth (a real video's page): the frames from run.yaml's input.
"$SDSLAM" report --run run --out run/report_no_truth.html --quiet
"$PY" "$SRC/tests/report/browser_check.py" run/report_no_truth.html
# A sweep's page links a page per cell.
cat > sweep.yaml <<'YAML'
name: report_test
frames: 30
width: 320
height: 240
scenes: [mandala]
levels: [1]
modes: [sd, defslam]
seeds: [2]
run:
  system.sequential: true
YAML
"$SDSLAM" sweep --config sweep.yaml --out sweep --jobs 2 --keep-sequences --no-plots --quiet >/dev/null
"$SDSLAM" report --sweep sweep --quiet
"$PY" "$SRC/tests/report/browser_check.py" sweep/report.html --sweep
