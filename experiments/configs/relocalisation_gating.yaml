# The exploration's relocalisation bounds with the map-fit and join gates of
# accuracy_gating.yaml (docs/results.md, "The gates alone"): lens covered and pulled out, 3
# seeds, SD mode with relocalisation (12 runs, about 3 minutes with --jobs 2); the defaults'
# rows are relocalisation.yaml's.
#   sdslam sweep --config experiments/configs/relocalisation_gating.yaml --out OUT
name: relocalisation_gating
description: exploration, covered lens and pull-out, the map-fit and join gates on the defaults
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: cover_gating08
    set: {system.mapping.map_fit_only_when_needed: true, system.join.min_map_inliers: 0.8}
  - name: cover_gating03
    set: {system.mapping.map_fit_only_when_needed: true, system.join.min_map_inliers: 0.3}
  - name: pullout_gating08
    set: {lost_mode: pullout, system.mapping.map_fit_only_when_needed: true, system.join.min_map_inliers: 0.8}
  - name: pullout_gating03
    set: {lost_mode: pullout, system.mapping.map_fit_only_when_needed: true, system.join.min_map_inliers: 0.3}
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
  # The defaults before the map-fit and join gates (commit dba85cd), which this sweep's
  # tables predate; a variant's `set` overrides them.
  system.mapping.map_fit_only_when_needed: false
  system.join.min_map_inliers: 0
  system.mapping.map_fit_lift_outside_above: 0
  system.join.lift_outside_above: 0
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
