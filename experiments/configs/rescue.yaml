# Step 1's rigid rescue (system.step1.rescue_below; off by default) on the exploration scene,
# where the camera sweeps up to ~25 px a frame onto new tissue: covered lens and pull-out,
# 3 seeds, SD mode, the defaults against the rescue at 0.5 (docs/system.md).
#   sdslam sweep --config experiments/configs/rescue.yaml --out OUT
name: rescue
description: exploration, covered lens and pull-out, SD mode, without and with step 1's rigid rescue
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: cover
  - name: cover_rescue
    set:
      system.step1.rescue_below: 0.5
  - name: pullout
    set:
      lost_mode: pullout
  - name: pullout_rescue
    set:
      lost_mode: pullout
      system.step1.rescue_below: 0.5
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
