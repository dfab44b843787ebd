# What each part of the paper's tracking is worth, on mandala levels 2 and 4 (SD mode),
# 3 seeds, 300 frames.
name: ablation
description: step-1 tracker, SSIM, step 2, camera prior, template grid, sequential vs parallel
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [2, 4]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: default
  - name: step1_gain_bias            # eq. 2, translation only, instead of the warped homography
    set: {system.step1.homography: false}
  - name: step1_basic                # eq. 1, no photometric model
    set: {system.step1.homography: false, system.step1.tracker.model: basic}
  - name: no_ssim
    set: {system.step1.tracker.ssim.enabled: false, system.step2.tracker.ssim.enabled: false}
  - name: no_step2                   # the local-map search never re-finds a point
    set: {system.step2.enabled: false}
  - name: no_camera_prior
    set: {system.sft.camera_prior: "0,0,0,0,0,0"}
  - name: grid10
    set: {system.mapping.templ.grid: 10}
  - name: parallel                   # mapping in its own thread
    set: {system.sequential: false}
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
