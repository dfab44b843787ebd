# lasting_window_first.yaml with the window only on a plane start
# (system.mapping.window.plane_only: true): where the NRSfM rival replaced the plane the window
# made every mandala run at levels 0-2 worse, where the plane was kept it helped
# (docs/results.md, "Tracks that last with the window adjustment"):
#   sdslam sweep --config experiments/configs/lasting_window_plane.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: lasting_window_plane
description: SD mode, mandala 0-4, 8 seeds, the defaults plus --lasting-tracks and the window adjustment at the first 6 keyframes of a plane start
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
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
  time: "01:30:00"
  cpus: 2
  mem: 2G
