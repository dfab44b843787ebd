# The accuracy issue's stability bar: the same SD runs as accuracy.yaml's defaults (mandala
# levels 0-4, 8 seeds, 300 frames at 640x480, sequential) with the per-frame problem solved by
# Ceres (the default) and by the banded Levenberg-Marquardt over the same residuals
# (`--solver banded`). The bar: rmse_mm differs by less than 20 % between the two on every run.
#   sdslam sweep --config experiments/configs/accuracy_solver.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy_solver
description: SD mode, mandala levels 0-4, 8 seeds, Ceres against the banded solver
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: banded
    set: {system.sft.solver: banded}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
