# Tracks that last (`sdslam run --lasting-tracks`, docs/system.md): step 1 seeded by the
# previous image's flow, points the optimisation rejects followed on, later templates keeping
# the replaced one's rest shape and points and taking new points only beyond it; on the
# accuracy issue's grid: mandala levels 0-4, seeds 1-8, 300 frames at 640x480, sequential
# (40 runs). Against the defaults of accuracy.yaml, cell by cell:
#   sdslam sweep --config experiments/configs/accuracy_lasting.yaml --out OUT
#   (head -1 ACC/results.csv; grep ',default,sd,' ACC/results.csv; tail -n +2 OUT/results.csv) > BOTH/results.csv
#   scripts/accuracy_bars.py BOTH/results.csv      # BOTH/cells: both sweeps' cells, for the trend
# where ACC is accuracy.yaml's sweep at the same commit.
name: accuracy_lasting
description: SD mode, mandala levels 0-4, 8 seeds, tracks that last (--lasting-tracks)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: lasting
    set: {system.step1.flow_prior: true, system.step1.prior_fallback: true, system.step1.keep_rejected: 30, system.mapping.carry_rest: true, system.mapping.carry_untracked: true, system.mapping.join_outside_old: true, system.mapping.reanchor_new_template: false, system.mapping.tri_ref_from_estimate: false}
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
