#!/usr/bin/env bash
# ctest `slurm_sweep` (label slurm): the smoke sweep (4 cells) through a real one-node Slurm
# cluster started by scripts/slurm_local.sh and stopped again. Skipped (exit 77, and says why)
# where Slurm is not installed or the test is not root.
#   usage: slurm_sweep_test.sh SDSLAM_BINARY SOURCE_DIR
set -euo pipefail
SDSLAM=$1
SRC=$2
for tool in sbatch slurmctld slurmd munged; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIPPED: $tool not found: Slurm is not installed (scripts/install_deps.sh installs slurm-wlm and munge)"
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIPPED: starting the one-node Slurm cluster needs root"
  exit 77
fi
if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; then
  echo "SKIPPED: a Slurm daemon is already running on this machine; this test starts its own"
  exit 77
fi
WORK=$(mktemp -d /tmp/sdslam_slurm_test.XXXXXX)
export SDSLAM_SLURM_DIR=$WORK/cluster
cleanup() { "$SRC/scripts/slurm_local.sh" stop >/dev/null 2>&1 || true; rm -rf "$WORK"; }
trap cleanup EXIT
"$SRC/scripts/slurm_local.sh" start
export SLURM_CONF=$SDSLAM_SLURM_DIR/slurm.conf
timeout 900 "$SDSLAM" sweep --config "$SRC/experiments/configs/smoke.yaml" --out "$WORK/out" \
  --backend slurm --wait --no-plots
rows=$(($(wc -l < "$WORK/out/results.csv") - 1))
ok=$(grep -c ',ok,' "$WORK/out/results.csv" || true)
tasks=$(ls "$WORK/out/slurm"/cell_*.out | wc -l)
echo "slurm_sweep: $rows rows, $ok ok, $tasks array task logs"
[ "$rows" -eq 4 ] && [ "$ok" -eq 4 ] && [ "$tasks" -eq 4 ] || { cat "$WORK/out/summary.md"; exit 1; }
grep -q "SBATCH --array=0-3" "$WORK/out/slurm/array.sh"
# Submitted again: every cell is done, only the collect job runs.
timeout 300 "$SDSLAM" sweep --config "$SRC/experiments/configs/smoke.yaml" --out "$WORK/out" \
  --backend slurm --wait --no-plots | tee "$WORK/again.log"
if grep -q "Slurm array job" "$WORK/again.log"; then echo "resubmitted done cells"; exit 1; fi
echo "slurm_sweep: passed"
