# The template's grid (system.mapping.templ.grid, 14 nodes a side by default) against a finer
# one, 17 nodes a side: the mandala's level-4 crests bend the print between the 14 x 14 grid's
# nodes. SD, mandala levels 0-4, seeds 1-8, 300 frames at 640x480, sequential, 80 cells.
# Session 41, not kept: level 4's worst seed and its error trend gain, levels 1-3 lose
# (docs/results.md, "A finer template").
#   sdslam sweep --config experiments/configs/template_grid.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: template_grid
description: SD, mandala levels 0-4, 8 seeds, the template grid at 14 (default) / 17 nodes a side
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: grid17
    set: {system.mapping.templ.grid: 17}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
