# Masking (paper III-D) where it matters: the heart with two large, textured, specular tools
# crossing much of the view for most of the sequence (--tool-size 1.8 --tool-span 0.9
# --tool-textured). Both modes without a mask, with the ground-truth masks and with the CNN
# tool segmenter's (assets/models/tool_segmenter); the table's tool_point_fraction says how
# many of the points used lay on the tools.
name: masking
description: heart with tools that matter; no mask, ground-truth masks, CNN masks
frames: 200
width: 640
height: 480
scenes: [heart]
modes: [sd, defslam]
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
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
