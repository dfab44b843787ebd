# Step 2's rescue keeping the last tracked frame's shape (system.step2.rescue_keeps_shape) on
# the exploration, lens covered and pulled out, SD, seeds 1-3, against the defaults: the
# relocalisation bounds (docs/relocalisation.md). 12 cells, about 4 minutes with 2 jobs.
#   sdslam sweep --config experiments/configs/rescue_shape.yaml --out OUT
name: rescue_shape
description: exploration covered / pulled out, SD, 3 seeds, the defaults against step 2's rescue keeping the last shape
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: cover
  - name: cover_keep_shape
    set: {system.step2.rescue_keeps_shape: true}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_keep_shape
    set: {lost_mode: pullout, system.step2.rescue_keeps_shape: true}
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
