# How far a map-fit template reaches past the map's points (system.mapping.map_fit_reach_px,
# 40 px by default until session 40, 80 since: this table is why) on the exploration, which walks onto tissue the first template does not
# cover: a later template fitted to the map's own estimate covers a keyframe's points only
# within that many pixels of a point the map has, so on new ground the local map shrinks
# until the run is lost (frames 46-50 and 97-101 of seed 1, each followed by a new map).
# SD alone, covered and pulled out, seeds 1-5; 40 (cover, pullout: the default of session 39,
# pinned in run:) / 80 / 120. Session 39; its effect on the other scenes:
# docs/relocalisation.md.
#   sdslam sweep --config experiments/configs/map_fit_reach.yaml --out OUT
name: map_fit_reach
description: exploration, covered and pulled out, SD, map_fit_reach_px 40 (the default until session 40) / 80 / 120
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd]
seeds: [1, 2, 3, 4, 5]
variants:
  - name: cover
  - name: cover_r80
    set: {system.mapping.map_fit_reach_px: 80}
  - name: cover_r120
    set: {system.mapping.map_fit_reach_px: 120}
  - name: pullout
    set: {lost_mode: pullout}
  - name: pullout_r80
    set: {lost_mode: pullout, system.mapping.map_fit_reach_px: 80}
  - name: pullout_r120
    set: {lost_mode: pullout, system.mapping.map_fit_reach_px: 120}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.mapping.map_fit_reach_px: 40   # the default of session 39 (80 since session 40)
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
