# The exploration's relocalisation bounds with the variants of gates_lift.yaml: lens covered
# and pulled out, 3 seeds, SD with relocalisation (24 runs, about 4 minutes with --jobs 2;
# the defaults' rows are relocalisation.yaml's).
#   sdslam sweep --config experiments/configs/gates_lift_exploration.yaml --out OUT
name: gates_lift_exploration
description: exploration, covered lens and pull-out, the gates' lift over new ground and without it
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: cover
  - name: cover_no_join_lift
    set: {system.join.lift_outside_above: 0}
  - name: cover_lift03
    set: {system.mapping.map_fit_lift_outside_above: 0.3, system.join.lift_outside_above: 0.3}
  - name: cover_no_lift
    set: {system.mapping.map_fit_lift_outside_above: 0, system.join.lift_outside_above: 0}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_no_join_lift
    set: {lost_mode: pullout, system.join.lift_outside_above: 0}
  - name: pullout_lift03
    set: {lost_mode: pullout, system.mapping.map_fit_lift_outside_above: 0.3, system.join.lift_outside_above: 0.3}
  - name: pullout_no_lift
    set: {lost_mode: pullout, system.mapping.map_fit_lift_outside_above: 0, system.join.lift_outside_above: 0}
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
