# map_fit_reach.yaml's option on the heart of medical.yaml (SD, with and without the tool's
# ground-truth mask; against medical.yaml's SD heart rows) (session 39). Those rows had the
# reach at 40 px, the default until session 40; at 80, the default since, they are these rows.
# docs/relocalisation.md.
#   sdslam sweep --config experiments/configs/map_fit_reach_heart.yaml --out OUT
name: map_fit_reach_heart
description: SD, heart (medical.yaml's, with and without masks), map_fit_reach_px 80
frames: 300
width: 640
height: 480
scenes: [heart]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: default
    set: {system.mapping.map_fit_reach_px: 80}
  - name: gt_masks
    set: {input.gt_masks: true, system.mapping.map_fit_reach_px: 80}
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
