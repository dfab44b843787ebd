# How far each frame's solve must go for the run not to depend on the solver, at level 4
# (session 38): more iterations in every round, a tighter tolerance, or only the last solve
# continued (system.sft.final_round_iterations; 15 by default since session 38: accuracy.yaml's
# default and ceres rows), each with the banded solver and with Ceres over the same
# residuals (the stability bar: the two within 20 % in rmse_mm). Mandala level 4, 8 seeds,
# 300 frames at 640x480, sequential; 80 cells.
#   sdslam sweep --config experiments/configs/level4_final_solve.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv --pair it10:it10c --pair it15:it15c \
#     --pair it15t8:it15t8c --pair f10:f10c --pair i3f15:i3f15c
name: level4_final_solve
description: SD mode, mandala level 4, 8 seeds, iterations per round, tolerance and the continued last solve, banded and Ceres
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: it10                     # 10 iterations a round, no continued solve
    set: {system.sft.iterations_per_round: 10, system.sft.final_round_iterations: 0}
  - name: it10c
    set: {system.sft.solver: ceres, system.sft.iterations_per_round: 10, system.sft.final_round_iterations: 0}
  - name: it15                     # 15 a round
    set: {system.sft.iterations_per_round: 15, system.sft.final_round_iterations: 0}
  - name: it15c
    set: {system.sft.solver: ceres, system.sft.iterations_per_round: 15, system.sft.final_round_iterations: 0}
  - name: it15t8                   # 15 a round, every round to 1e-8
    set: {system.sft.iterations_per_round: 15, system.sft.function_tolerance: 1e-8, system.sft.final_round_iterations: 0}
  - name: it15t8c
    set: {system.sft.solver: ceres, system.sft.iterations_per_round: 15, system.sft.function_tolerance: 1e-8, system.sft.final_round_iterations: 0}
  - name: f10                      # five a round, the last solve continued to 10
    set: {system.sft.final_round_iterations: 10}
  - name: f10c
    set: {system.sft.solver: ceres, system.sft.final_round_iterations: 10}
  - name: i3f15                    # three a round, the last solve continued to 15
    set: {system.sft.iterations_per_round: 3, system.sft.final_round_iterations: 15}
  - name: i3f15c
    set: {system.sft.solver: ceres, system.sft.iterations_per_round: 3, system.sft.final_round_iterations: 15}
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
