# The map-fit and join gates' lift over new ground (docs/results.md, "The map-fit and join
# gates"): the defaults lift both gates while more than 0.4 of the tracked points lie off the
# template (system.mapping.map_fit_lift_outside_above, system.join.lift_outside_above);
# against the join gate's lift off, both at 0.3, and neither lifted (the gates alone of
# accuracy_gating.yaml's gating08). Mandala level 4, seeds 1-8, 300 frames, sequential: 32
# runs, about 9 minutes with --jobs 2. The exploration's bounds with the same variants:
# gates_lift_exploration.yaml; the defaults' rows at levels 0-4 are accuracy.yaml's.
#   sdslam sweep --config experiments/configs/gates_lift.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: gates_lift
description: SD mode, mandala level 4, 8 seeds, the gates' lift over new ground and without it
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: no_join_lift
    set: {system.join.lift_outside_above: 0}
  - name: lift03
    set: {system.mapping.map_fit_lift_outside_above: 0.3, system.join.lift_outside_above: 0.3}
  - name: no_lift
    set: {system.mapping.map_fit_lift_outside_above: 0, system.join.lift_outside_above: 0}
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
