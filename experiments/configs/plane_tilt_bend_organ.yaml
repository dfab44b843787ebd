# plane_tilt_bend.yaml's option on the organ (levels 1-3, seeds 1-3), whose NRSfM starts are truly
# curved (non-planarity 0.0050-0.0114; seed 1's, 0.0050-0.0051, within the option's reach): the
# defaults of session 40 against 0.006. Session 40's candidate, the default since session 41.
#   sdslam sweep --config experiments/configs/plane_tilt_bend_organ.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: plane_tilt_bend_organ
description: SD, organ levels 1-3, 3 seeds, the tilt search against NRSfM starts of non-planarity up to 0.004 (the default until session 41) / 0.006 (since)
frames: 300
width: 640
height: 480
scenes: [organ]
levels: [1, 2, 3]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: default
  - name: bend6
    set: {system.init.plane_tilt_nrsfm_max_bend: 0.006}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
