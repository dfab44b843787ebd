# The paper's Table II analogue: the medical scenes, both modes, 3 seeds. The heart has a
# surgical tool: once with its ground-truth mask removed before tracking (--gt-masks), once
# without any mask (the gt_masks variant runs on the heart only). Exploration loses the view (a covered lens) and finds it again.
name: medical
description: organ, heart (with and without tool masks), exploration; both modes
frames: 300
width: 640
height: 480
scenes: [organ, heart, exploration]
modes: [sd, defslam]
seeds: [1, 2, 3]
variants:
  - name: default
  - name: gt_masks                 # the tool's ground-truth mask removed before tracking
    scenes: [heart]
    set:
      input.gt_masks: true
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
