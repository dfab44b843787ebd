# One option at a time on top of gate3 (accuracy_templates.yaml) at mandala level 4, seeds 1-8,
# 300 frames, 640x480, sequential (64 runs, about 20 minutes with --jobs 2; docs/results.md,
# "One option at a time at level 4"). Against gate3's own cells (accuracy_solver.yaml):
#   sdslam sweep --config experiments/configs/accuracy_level4_options.yaml --out OUT
#   rest1:     the pull toward rest 3 -> 1
#   bend5:     bending 20 -> 5
#   win15:     step 1 patches 11 -> 15 px
#   rings2:    free nodes two rings around the observed faces
#   restart:   the second start halfway back to rest
#   nofallback: no flow-prior fallback where the patch fails
#   levels2:   two levels of the warped step from the prior
#   gate1:     a track 1 px (not 1.5) from the prior at most
name: accuracy_level4_options
description: SD mode, mandala level 4, 8 seeds, gate3 with one option changed
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: rest1
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.sft.rest_weight: 1}
  - name: bend5
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.sft.bending_weight: 5}
  - name: win15
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.step1.tracker.lk.window: 15}
  - name: rings2
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.sft.rings: 2}
  - name: restart
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.sft.restart_blend: 0.5}
  - name: nofallback
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: false, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3}
  - name: levels2
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.step1.prior_levels: 2}
  - name: gate1
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false, system.mapping.map_fit_only_when_needed: true, system.keyframes.out_of_view: 0.3, system.join.min_map_inliers: 0.3, system.step1.prior_gate_px: 1.0}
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
  time: "00:40:00"
  cpus: 2
  mem: 2G
