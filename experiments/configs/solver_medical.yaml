# The per-frame solver on the medical scenes: Ceres (the default), the banded
# Levenberg-Marquardt (`system.sft.solver: banded`, 0.7-0.85x the frame time at level 4) and the
# banded one with the exact Gauss-Newton matrix (`system.sft.banded_narrow: false`). The
# exploration, seeds 1-6, lens covered and pulled out (the relocalisation bounds), and the organ
# at level 2, seeds 1-6. SD alone, sequential. docs/results.md, "The solver on the medical
# scenes":
#   sdslam sweep --config experiments/configs/solver_medical.yaml --out OUT
name: solver_medical
description: exploration (covered, pulled out) and organ, seeds 1-6, Ceres against the banded solver
frames: 300
width: 640
height: 480
scenes: [exploration, organ]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6]
variants:
  - name: ceres
  - name: banded
    set: {system.sft.solver: banded}
  - name: banded_wide
    set: {system.sft.solver: banded, system.sft.banded_narrow: false}
  - name: pullout_ceres
    scenes: [exploration]
    set: {lost_mode: pullout}
  - name: pullout_banded
    scenes: [exploration]
    set: {lost_mode: pullout, system.sft.solver: banded}
  - name: pullout_banded_wide
    scenes: [exploration]
    set: {lost_mode: pullout, system.sft.solver: banded, system.sft.banded_narrow: false}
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
