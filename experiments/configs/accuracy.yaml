# The accuracy issue's measurement: the SD system over the mandala's five deformation levels
# and 8 seeds, 300 frames at 640x480, sequential; the defaults (since session 41 the turned
# plane is tried against NRSfM starts of non-planarity up to 0.006, was 0.004; since session
# 40 a map-fit template reaches 80 px past the map's points, was 40; since session 39 the banded
# solver's factorisation right-looking: session 38's table, rounded the old way, is what this
# config gives with `system.sft.banded_factorisation: by-rows` in its run: map; since session
# 38 the last solve
# of each frame's rounds continued to 15 iterations at 1e-8; since session 37 the plane start
# turned to the surface's tilt; since session 33 step 1 from the previous image's flow with
# the rejected points followed on, no step-2 optimisation after a good step 1, the banded
# solver) against the same system with Ceres over the same residuals (the stability bar), and
# against the defaults of session 40 (session40: the turned plane against NRSfM starts up to
# 0.004); 120 runs, 40 sequences shared by the three variants. The table of session 40 (with
# its session39 rows, the reach at 40 px): accuracy_session40.yaml; of session 39 (with its
# session37 rows, five iterations a round): accuracy_session39.yaml. The defaults of sessions 33-36 and
# before session 33 (this table's `fronto` and `previous` rows until session 37):
# accuracy_history.yaml. The bars: rmse_mm at most half of the paper's Table I on every seed,
# scale_drift in [0.8, 1.25], tracked >= 0.95; and (stability) the two solvers within 20 % of
# each other in rmse_mm on every run.
#   sdslam sweep --config experiments/configs/accuracy.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy
description: SD mode, mandala levels 0-4, 8 seeds, the defaults against Ceres and against the defaults of session 40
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
  - name: session40                # the defaults of session 40: the turned plane up to 0.004
    set: {system.init.plane_tilt_nrsfm_max_bend: 0.004}
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
