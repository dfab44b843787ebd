# The accuracy issue's measurement: the SD system over the mandala's five deformation levels
# and 8 seeds, 300 frames at 640x480, sequential; the defaults (since session 33: step 1 from
# the previous image's flow with the rejected points followed on, no step-2 optimisation after
# a good step 1, the banded solver) against the same system with Ceres over the same residuals
# (the stability bar), and against the defaults before session 33 (previous: the values of
# experiments/run_configs/defaults_session32.yaml), and against the defaults of sessions 33-36
# (fronto: the plane start fronto-parallel, without session 37's tilt search); 160 runs, 40
# sequences shared by the four variants. The bars: rmse_mm at most half of the paper's Table I
# on every seed, scale_drift in [0.8, 1.25], tracked >= 0.95; and (stability) the two solvers
# within 20 % of each other in rmse_mm on every run.
#   sdslam sweep --config experiments/configs/accuracy.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy
description: SD mode, mandala levels 0-4, 8 seeds, the defaults against Ceres, against the fronto-parallel plane start and against the defaults before session 33
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: ceres                    # the same residuals solved by Ceres (the stability bar)
    set: {system.sft.solver: ceres}
  - name: fronto                   # the plane start fronto-parallel (the defaults before session 37)
    set: {system.init.plane_tilt_search: false}
  - name: previous                 # the defaults before session 33
    set:
      system.step1.flow_prior: false
      system.step1.prior_fallback: false
      system.step1.keep_rejected: 0
      system.step2.refine: true
      system.step2.rescue_shape_weight: 0
      system.sft.solver: ceres
      system.init.plane_tilt_search: false
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
