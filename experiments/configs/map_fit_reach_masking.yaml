# map_fit_reach.yaml's option on masking.yaml's heart (SD; against masking.yaml's SD rows)
# (session 39). Those rows had the reach at 40 px, the default until session 40; at 80, the
# default since, they are these rows. docs/relocalisation.md.
#   sdslam sweep --config experiments/configs/map_fit_reach_masking.yaml --out OUT
name: map_fit_reach_masking
description: SD, heart with tools that matter, no mask / ground-truth / CNN masks, map_fit_reach_px 80
frames: 200
width: 640
height: 480
scenes: [heart]
modes: [sd]
seeds: [1, 2, 3]
simulate:
  tools: 2
  tool_style.size: 1.8
  tool_style.span: 0.9
  tool_style.textured: true
variants:
  - name: no_mask
  - name: gt_masks
    set:
      input.mask: gt
  - name: cnn
    set:
      input.mask: cnn
run:
  # The turned plane's reach into NRSfM starts its tables were measured with (0.006 since
  # session 41).
  system.init.plane_tilt_nrsfm_max_bend: 0.004
  system.mapping.map_fit_reach_px: 80
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
