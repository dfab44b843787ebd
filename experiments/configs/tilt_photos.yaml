# The plane start's tilt search (the default since session 37) on prints it was not chosen on:
# the mandala printed with two photographs (matplotlib's grace_hopper.jpg, python3-skimage's
# coffee.png), levels 1 and 3, seeds 11-12 (no other sweep uses them), the default against the
# fronto-parallel plane start of sessions 33-36. 16 cells, about 5 minutes with 2 jobs
# (docs/results.md, "The plane start turned to the surface's tilt").
#   sdslam sweep --config experiments/configs/tilt_photos.yaml --out OUT
name: tilt_photos
description: mandala printed with two photographs, levels 1 and 3, seeds 11-12, the turned plane start against the fronto-parallel one
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [1, 3]
modes: [sd]
seeds: [11, 12]
variants:
  - name: grace
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg}
  - name: grace_fronto
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, system.init.plane_tilt_search: false}
  - name: coffee
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png}
  - name: coffee_fronto
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, system.init.plane_tilt_search: false}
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
  # Five iterations a round: the defaults its table was measured with (session 37; the
  # continued last solve, the default since session 38, is not measured here).
  system.sft.final_round_iterations: 0
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
