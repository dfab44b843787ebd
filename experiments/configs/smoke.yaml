# The smallest sweep: 4 cells of 40 frames at 320x240 (a minute on 2 cores). For the tests
# and for a first try:  sdslam sweep --config experiments/configs/smoke.yaml --out /tmp/smoke
name: smoke
description: mandala levels 0 and 2, both modes, one seed
frames: 40
width: 320
height: 240
scenes: [mandala]
levels: [0, 2]
modes: [sd, defslam]
seeds: [1]
run:
  system.sequential: true   # deterministic cells (mapping in the tracking thread)
slurm:
  time: "00:20:00"
  cpus: 1
  mem: 1G
