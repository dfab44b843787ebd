# The accuracy issue's measurement: the SD system over the mandala's five deformation levels
# and 8 seeds, 300 frames at 640x480, sequential; the defaults against the same system with the
# window adjustment of the rest shape at every keyframe (slam/deformation/window_ba.h; 80 runs,
# 40 sequences shared by the two variants). The bar: rmse_mm at most half of the
# paper's Table I on every seed, scale_drift in [0.8, 1.25], tracked >= 0.95.
#   sdslam sweep --config experiments/configs/accuracy.yaml --out OUT
name: accuracy
description: SD mode, mandala levels 0-4, 8 seeds, with and without the window adjustment
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: window
    set: {system.mapping.window.enabled: true}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
