# plane_tilt_bend.yaml's option solved by Ceres (the stability bar: the same run with Ceres and
# the banded solver within 20 %): mandala levels 2-3, seeds 1-8, against accuracy_session40.yaml's
# `ceres` rows (the defaults of session 40 with Ceres) and plane_tilt_bend.yaml's `bend6` rows.
# Session 40's candidate, the default since session 41.
#   sdslam sweep --config experiments/configs/plane_tilt_bend_ceres.yaml --out OUT
name: plane_tilt_bend_ceres
description: SD, mandala levels 2-3, 8 seeds, Ceres, the tilt search against NRSfM starts of non-planarity up to 0.006
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [2, 3]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: ceres_bend6
    set: {system.sft.solver: ceres, system.init.plane_tilt_nrsfm_max_bend: 0.006}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
