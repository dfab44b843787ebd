# Step 2's rescue pulled toward the last tracked shape (the default since session 35,
# system.step2.rescue_shape_weight 1000) against no pull (0), on the exploration printed with
# two photographs instead of its procedural tissue, lens covered and pulled out, SD, seeds 7
# and 8 (none used to choose the weight): data the choice did not see (docs/relocalisation.md).
# grace_hopper.jpg comes with python3-matplotlib (scripts/install_deps.sh), coffee.png with
# python3-skimage. 16 cells, about 6 minutes with 2 jobs.
#   sdslam sweep --config experiments/configs/rescue_shape_photos.yaml --out OUT
name: rescue_shape_photos
description: exploration printed with photographs, covered / pulled out, SD, seeds 7-8, step 2's rescue pulled toward the last shape or free
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [7, 8]
variants:
  - name: coffee_cover
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png}
  - name: coffee_cover_no_pull
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, system.step2.rescue_shape_weight: 0}
  - name: coffee_pullout
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, lost_mode: pullout}
  - name: coffee_pullout_no_pull
    set: {texture: /usr/lib/python3/dist-packages/skimage/data/coffee.png, lost_mode: pullout, system.step2.rescue_shape_weight: 0}
  - name: grace_cover
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg}
  - name: grace_cover_no_pull
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, system.step2.rescue_shape_weight: 0}
  - name: grace_pullout
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, lost_mode: pullout}
  - name: grace_pullout_no_pull
    set: {texture: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg, lost_mode: pullout, system.step2.rescue_shape_weight: 0}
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
  # Without the plane start's tilt search (the default since session 37), which this
  # sweep's tables predate.
  system.init.plane_tilt_search: false
  system.sft.final_round_iterations: 0
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
