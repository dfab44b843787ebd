# The per-frame problem's outlier rounds loosened (system.sft.outlier_thresholds_px, 6,4,2.5 by
# default): on mandala level 4 seed 5 the last round, 2.5 px, drops observations that follow
# their surface point (docs/results.md, "A finer template"). Its last threshold at 3.5 and at
# 4 px, SD, mandala levels 1-4, seeds 1-8, 300 frames at 640x480, sequential, against
# accuracy.yaml's default rows (the same defaults). Session 41, not kept (docs/results.md).
#   sdslam sweep --config experiments/configs/outlier_rounds_loose.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv --pair out35:out4
name: outlier_rounds_loose
description: SD, mandala levels 1-4, 8 seeds, the last outlier round at 3.5 / 4 px (2.5 by default)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4, 3, 2, 1]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: out35
    set: {system.sft.outlier_thresholds_px: "6,4,3.5"}
  - name: out4
    set: {system.sft.outlier_thresholds_px: "6,4,4"}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
