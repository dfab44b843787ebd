# The turned plane against an NRSfM start that is nearly a plane
# (system.init.plane_tilt_nrsfm_max_bend, 0.006 by default since session 41, 0.004 before): at
# 0.006 the tilt search also runs against the NRSfM starts of non-planarity 0.004-0.006 (mandala
# level 2 seeds 5 and 7, level 3 seeds 2-4 of seeds 1-8; the mandala is flat at frame 0), and the
# replay decides between them as before. Mandala levels 2-3, seeds 1-8 (the other levels' starts
# are outside that range: levels 0-1 at most 0.0023, level 4 keeps the plane), SD, the defaults of
# session 40 against 0.006. Session 40's candidate, the default since session 41. Its organ rows:
# plane_tilt_bend_organ.yaml.
#   sdslam sweep --config experiments/configs/plane_tilt_bend.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv --pair default:bend6
name: plane_tilt_bend
description: SD, mandala levels 2-3, 8 seeds, the tilt search against NRSfM starts of non-planarity up to 0.004 (the default until session 41) / 0.006 (since)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [2, 3]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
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
