# template_grid.yaml's finer template (system.mapping.templ.grid 17 against the default 14) on
# the low-texture organ, levels 1-3, seeds 1-3, SD, 300 frames at 640x480, sequential (the
# organ's bar: rmse_mm <= 1.5 on every run, camera_surface_rot_deg under 5). Session 41, a
# candidate, not the default.
#   sdslam sweep --config experiments/configs/template_grid_organ.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: template_grid_organ
description: SD, organ levels 1-3, 3 seeds, the template grid at 14 (default) / 17 nodes a side
frames: 300
width: 640
height: 480
scenes: [organ]
levels: [1, 2, 3]
modes: [sd]
seeds: [1, 2, 3]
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
