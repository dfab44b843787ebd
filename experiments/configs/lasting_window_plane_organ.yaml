# lasting_window_plane.yaml's variant on the organ (levels 1-3, seeds 1-3; against
# accuracy_organ.yaml's defaults and lasting_gates_organ.yaml):
#   sdslam sweep --config experiments/configs/lasting_window_plane_organ.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: lasting_window_plane_organ
description: SD mode, organ 1-3, 3 seeds, the defaults plus --lasting-tracks and the window adjustment on a plane start
frames: 300
width: 640
height: 480
scenes: [organ]
levels: [1, 2, 3]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: lasting_window_plane
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.window.enabled: true, system.mapping.window.first_keyframes: 6, system.mapping.window.plane_only: true}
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
