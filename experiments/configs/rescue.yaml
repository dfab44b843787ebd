# Step 1's rigid rescue (system.step1.rescue_below, 0.5) and a new map after 5 lost frames
# (system.loss.reinit_after, 5), the defaults since they met the relocalisation bounds on
# every run here, on the exploration scene, where the camera sweeps up to ~25 px a frame onto
# new tissue: covered lens and pull-out, 3 seeds, SD mode: the defaults, each of the two
# turned back, and both (the defaults before; docs/system.md, docs/relocalisation.md).
#   sdslam sweep --config experiments/configs/rescue.yaml --out OUT
name: rescue
description: exploration, covered lens and pull-out, SD mode, step 1's rigid rescue and a new map after 5 lost frames against the behaviour before
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: cover
  - name: cover_no_rescue
    set:
      system.step1.rescue_below: 0
  - name: cover_reinit10
    set:
      system.loss.reinit_after: 10
  - name: cover_before
    set:
      system.step1.rescue_below: 0
      system.loss.reinit_after: 10
  - name: pullout
    set:
      lost_mode: pullout
  - name: pullout_no_rescue
    set:
      lost_mode: pullout
      system.step1.rescue_below: 0
  - name: pullout_reinit10
    set:
      lost_mode: pullout
      system.loss.reinit_after: 10
  - name: pullout_before
    set:
      lost_mode: pullout
      system.step1.rescue_below: 0
      system.loss.reinit_after: 10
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
  # The SD defaults before session 33 (experiments/run_configs/defaults_session32.yaml),
  # which this sweep's tables predate; a variant's `set` overrides them.
  system.step1.flow_prior: false
  system.step1.prior_fallback: false
  system.step1.keep_rejected: 0
  system.step2.refine: true
  system.step2.rescue_shape_weight: 0
  system.sft.solver: ceres
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
