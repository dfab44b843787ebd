# Session 40's accuracy table, with the turned plane's reach into NRSfM starts of then pinned
# (system.init.plane_tilt_nrsfm_max_bend: 0.004; 0.006 since session 41): the SD system over
# the mandala's five levels and 8 seeds, 300 frames at 640x480, sequential; session 40's
# defaults against Ceres and against the defaults of session 39 (session39: the map-fit reach
# at 40 px); 120 runs. Its default rows are accuracy.yaml's session40 rows. The table of today's
# defaults: accuracy.yaml.
#   sdslam sweep --config experiments/configs/accuracy_session40.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: accuracy_session40
description: session 40's accuracy table (plane_tilt_nrsfm_max_bend 0.004), SD mode, mandala levels 0-4, 8 seeds, the defaults against Ceres and against the defaults of session 39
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
  - name: session39                # the defaults of session 39: the map-fit reach at 40 px
    set: {system.mapping.map_fit_reach_px: 40}
run:
  system.init.plane_tilt_nrsfm_max_bend: 0.004   # the reach of then (0.006 since session 41)
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
