# Step 1's rigid rescue (system.step1.rescue_below; off by default) on the exploration scene,
# where the camera sweeps up to ~25 px a frame onto new tissue: covered lens and pull-out,
# 3 seeds, SD mode: the defaults, the rescue at 0.5, a new map after 5 lost frames instead of
# 10, and both (docs/system.md, docs/relocalisation.md).
#   sdslam sweep --config experiments/configs/rescue.yaml --out OUT
name: rescue
description: exploration, covered lens and pull-out, SD mode, step 1's rigid rescue and a new map after 5 lost frames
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
  - name: cover_reinit5
    set:
      system.loss.reinit_after: 5
  - name: cover_rescue_reinit5
    set:
      system.step1.rescue_below: 0.5
      system.loss.reinit_after: 5
  - name: pullout
    set:
      lost_mode: pullout
  - name: pullout_rescue
    set:
      lost_mode: pullout
      system.step1.rescue_below: 0.5
  - name: pullout_reinit5
    set:
      lost_mode: pullout
      system.loss.reinit_after: 5
  - name: pullout_rescue_reinit5
    set:
      lost_mode: pullout
      system.step1.rescue_below: 0.5
      system.loss.reinit_after: 5
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
