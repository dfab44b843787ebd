# Level 4, seeds 1-8 (300 frames, 640x480, sequential): the banded solver's Levenberg-Marquardt
# damping schedule (system.sft.damping_start 1e-4, damping_down 0.3, damping_up 10 by
# default) against a higher start, a slower fall after accepted steps and a smaller rise
# after rejected ones. Session 36: more than half the attempts of a level-4 round are
# rejected (runs of 3-5 mid-round), so a schedule that wastes fewer could make the frame
# cheaper; it changes the outputs, so it is measured for accuracy too. 32 cells, about 6
# minutes with 2 jobs (docs/results.md, "The damping schedule at level 4").
#   sdslam sweep --config experiments/configs/level4_damping.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: level4_damping
description: mandala level 4, 8 seeds, the banded solver's damping schedule (start, fall, rise)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  - name: start1e-2
    set: {system.sft.damping_start: 0.01}
  - name: down0.6
    set: {system.sft.damping_down: 0.6}
  - name: up4
    set: {system.sft.damping_up: 4}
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
