# The accuracy table's older rows (docs/results.md "Accuracy over seeds" until session 37):
# session 37's defaults solved by Ceres (ceres37: the stability bar of then), the defaults of
# sessions 33-36 (fronto: the plane start fronto-parallel) and the defaults before session 33
# (previous: experiments/run_configs/defaults_session32.yaml's values), all with five
# iterations a round (no continued last solve: session 38's default). Their 120 rows are those
# of the session-37 table (accuracy.yaml's then `ceres`, `fronto` and `previous` variants) to
# the digit.
#   sdslam sweep --config experiments/configs/accuracy_history.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy_history
description: SD mode, mandala levels 0-4, 8 seeds, session 37's defaults with Ceres, the defaults of sessions 33-36 and before session 33
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: ceres37                  # session 37's defaults with Ceres (five iterations a round)
    set: {system.sft.solver: ceres, system.sft.final_round_iterations: 0}
  - name: fronto                   # the plane start fronto-parallel (the defaults of sessions 33-36)
    set: {system.init.plane_tilt_search: false, system.sft.final_round_iterations: 0}
  - name: previous                 # the defaults before session 33
    set:
      system.step1.flow_prior: false
      system.step1.prior_fallback: false
      system.step1.keep_rejected: 0
      system.step2.refine: true
      system.step2.rescue_shape_weight: 0
      system.sft.solver: ceres
      system.init.plane_tilt_search: false
      system.sft.final_round_iterations: 0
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
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
