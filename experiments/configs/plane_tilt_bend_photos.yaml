# plane_tilt_bend.yaml's option on data it was not chosen on: the mandala scene printed with two
# photographs instead of its mandala, levels 2-3, seeds 11-14, SD, the defaults of session 40
# against 0.006. grace_hopper.jpg comes with python3-matplotlib, coffee.png with python3-skimage
# (scripts/install_deps.sh). Session 40's candidate, the default since session 41.
#   sdslam sweep --config experiments/configs/plane_tilt_bend_photos.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv --pair grace:grace_bend6 --pair coffee:coffee_bend6
name: plane_tilt_bend_photos
description: SD, mandala printed with two photographs, levels 2-3, seeds 11-14, the tilt search against NRSfM starts of non-planarity up to 0.004 (the default until session 41) / 0.006 (since)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [2, 3]
modes: [sd]
seeds: [11, 12, 13, 14]
variants:
  - name: grace
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg}
  - name: grace_bend6
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, system.init.plane_tilt_nrsfm_max_bend: 0.006}
  - name: coffee
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png}
  - name: coffee_bend6
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, system.init.plane_tilt_nrsfm_max_bend: 0.006}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
