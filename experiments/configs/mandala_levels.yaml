# The paper's Table I analogue: SD-DefSLAM against the DefSLAM baseline over the mandala's
# five deformation levels, 5 seeds each, 300 frames at 640x480 (50 runs; 25 sequences, each
# shared by its two modes).  sdslam sweep --config experiments/configs/mandala_levels.yaml --out OUT
name: mandala_levels
description: mandala levels 0-4, modes sd and defslam, 5 seeds
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd, defslam]
seeds: [1, 2, 3, 4, 5]
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
