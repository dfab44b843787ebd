# template_grid.yaml's finer template (17 nodes a side) with a stiffer surface: the per-frame
# problem's bending weight (system.sft.bending_weight, 20 by default) at 40 and 80. The finer grid
# kept level 4's error from growing but fitted the tracks' noise at levels 1-3; against
# template_grid.yaml's rows (the defaults, and the grid at 17 with the weight at 20). SD, mandala
# levels 1-4 (level 0 did not move), seeds 1-8, 300 frames at 640x480, sequential, 64 cells.
# Session 41, not kept (docs/results.md, "A finer template").
#   sdslam sweep --config experiments/configs/template_grid_bending.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv --pair grid17_w40:grid17_w80
name: template_grid_bending
description: SD, mandala levels 1-4, 8 seeds, the template grid at 17 with the bending weight at 40 / 80
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: grid17_w40
    set: {system.mapping.templ.grid: 17, system.sft.bending_weight: 40}
  - name: grid17_w80
    set: {system.mapping.templ.grid: 17, system.sft.bending_weight: 80}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
