# Step 2's rescue (a frame step 1 failed on, brought back by step 2's re-found points alone) on
# the exploration, lens covered and pulled out, SD, seeds 1-5: the defaults (since session 35
# the rescued frame's nodes pulled toward the last tracked frame's shape,
# system.step2.rescue_shape_weight 1000) against no pull (0, the default before) and against
# the shape kept frozen (system.step2.rescue_keeps_shape): the relocalisation bounds
# (docs/relocalisation.md). 30 cells, about 10 minutes with 2 jobs.
#   sdslam sweep --config experiments/configs/rescue_shape.yaml --out OUT
name: rescue_shape
description: exploration covered / pulled out, SD, 5 seeds, step 2's rescue pulled toward the last shape (default), free, or frozen
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3, 4, 5]
variants:
  - name: cover
  - name: cover_no_pull
    set: {system.step2.rescue_shape_weight: 0}
  - name: cover_keep_shape
    set: {system.step2.rescue_shape_weight: 0, system.step2.rescue_keeps_shape: true}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_no_pull
    set: {lost_mode: pullout, system.step2.rescue_shape_weight: 0}
  - name: pullout_keep_shape
    set: {lost_mode: pullout, system.step2.rescue_shape_weight: 0, system.step2.rescue_keeps_shape: true}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  # The row-by-row banded factorisation its tables were measured with (until session 38;
  # the right-looking one, the default since session 39, rounds differently).
  system.sft.banded_factorisation: by-rows
  # The map-fit reach its tables were measured with (80 since session 40).
  system.mapping.map_fit_reach_px: 40
  system.sequential: true
  # Without the plane start's tilt search (the default since session 37), which this
  # sweep's tables predate.
  system.init.plane_tilt_search: false
  system.sft.final_round_iterations: 0
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
