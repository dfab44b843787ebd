# The map-fit reach of session 40 (system.mapping.map_fit_reach_px 80, the default) against
# session 39's (40) on data neither choice saw: the exploration printed with two photographs
# instead of its procedural tissue, lens covered and pulled out, SD, seeds 7 and 8
# (docs/relocalisation.md). grace_hopper.jpg comes with python3-matplotlib, coffee.png with
# python3-skimage (scripts/install_deps.sh). 16 cells, about 6 minutes with 2 jobs.
#   sdslam sweep --config experiments/configs/relocalisation_photos.yaml --out OUT
name: relocalisation_photos
description: exploration printed with photographs, covered / pulled out, SD, seeds 7-8, the map-fit reach at 80 px (default) and 40
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [7, 8]
variants:
  - name: coffee_cover
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png}
  - name: coffee_cover_r40
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, system.mapping.map_fit_reach_px: 40}
  - name: coffee_pullout
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, lost_mode: pullout}
  - name: coffee_pullout_r40
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, lost_mode: pullout, system.mapping.map_fit_reach_px: 40}
  - name: grace_cover
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg}
  - name: grace_cover_r40
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, system.mapping.map_fit_reach_px: 40}
  - name: grace_pullout
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, lost_mode: pullout}
  - name: grace_pullout_r40
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, lost_mode: pullout, system.mapping.map_fit_reach_px: 40}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
