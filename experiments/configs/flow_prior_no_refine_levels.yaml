# Levels 0-3 with the flow prior, the rejected points followed on and no step-2 optimisation,
# with Ceres and with the banded solver (the variants of flow_prior_level4.yaml); the defaults'
# and the flow prior's rows are flow_prior_levels.yaml's. (64 runs, 32 sequences; about 12
# minutes with 2 jobs.)
#   sdslam sweep --config experiments/configs/flow_prior_no_refine_levels.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: flow_prior_no_refine_levels
description: SD mode, mandala levels 0-3, 8 seeds, the flow prior with followed points without step 2's optimisation, Ceres and banded
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: flow_followed_no_refine
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.step2.min_refine_found: 100000}
  - name: flow_followed_no_refine_banded
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.step2.min_refine_found: 100000, system.sft.solver: banded}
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
  time: "00:40:00"
  cpus: 2
  mem: 2G
