# The accuracy sweep as it was before session 33's defaults (its tables in docs/results.md, at
# commit dba85cd), those defaults pinned in run: below. The SD system over the mandala's five
# deformation levels and 8 seeds, 300 frames at 640x480, sequential; the defaults (Ceres solves the per-frame
# problem) against the same system with the banded solver over the same residuals, and against
# the defaults before the map-fit and join gates (no_gates; 120 runs, 40 sequences shared by
# the three variants). The bars: rmse_mm at most half of the paper's Table I
# on every seed, scale_drift in [0.8, 1.25], tracked >= 0.95; and (stability) the two solvers
# within 20 % of each other in rmse_mm on every run.
#   sdslam sweep --config experiments/configs/accuracy_session32.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy_session32
description: SD mode, mandala levels 0-4, 8 seeds, Ceres against the banded solver and the defaults without the gates
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: banded
    set: {system.sft.solver: banded}
  - name: no_gates                 # the defaults before the gates (docs/system.md)
    set: {system.mapping.map_fit_only_when_needed: false, system.join.min_map_inliers: 0}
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
