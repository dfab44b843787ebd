# The map-fit and join gates against the defaults before them on the exploration's seeds 4-6
# (lens covered and pulled out; no table chose anything on them). 12 runs, about 3 minutes
# with --jobs 2.
#   sdslam sweep --config experiments/configs/gates_exploration_seeds.yaml --out OUT
name: gates_exploration_seeds
description: exploration seeds 4-6, covered and pulled out, the gates against the defaults before them
scenes: [exploration]
seeds: [4, 5, 6]
frames: 300
width: 640
height: 480
modes: [sd]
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
variants:
  - name: cover
  - name: cover_no_gates
    set: {system.mapping.map_fit_only_when_needed: false, system.join.min_map_inliers: 0}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_no_gates
    set: {lost_mode: pullout, system.mapping.map_fit_only_when_needed: false, system.join.min_map_inliers: 0}
