# New points deferred to the next template (system.join.embed_new_points: false, the lead of
# accuracy_join.yaml) on the medical scenes, SD mode, 3 seeds, against the defaults; the
# exploration covered (default) and pulled out (lost_mode only acts on the exploration: the
# organ's and heart's pullout cells repeat their default ones).
#   sdslam sweep --config experiments/configs/join_medical.yaml --out OUT
name: join_medical
description: SD, organ / heart / exploration (covered and pulled out), 3 seeds, the defaults against new points deferred to the next template
frames: 300
width: 640
height: 480
scenes: [organ, heart, exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: default
  - name: defer_new_points
    set: {system.join.embed_new_points: false}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_defer
    set: {lost_mode: pullout, system.join.embed_new_points: false}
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
