# Level 4, seeds 1-8 (300 frames, 640x480, sequential): one change at a time to the tracking,
# the optimisation's rounds and the join gate, against the defaults, looking for what drives
# seeds 2 and 5 (53.3 and 39.7 mm against the 24.1 mm bar). Session 35; none was kept
# (docs/results.md, "Level 4 seeds 2 and 5: one change at a time"). 144 cells, about 25
# minutes with 2 jobs. The pull on step 2's rescues (1000 since session 35) is pinned to 0, the
# value these figures were measured with (no default run has such a frame; some variants lose
# frames and might).
#   sdslam sweep --config experiments/configs/level4_probes.yaml --out OUT
#   scripts/accuracy_bars.py OUT/results.csv
name: level4_probes
description: mandala level 4, 8 seeds, the defaults against one change at a time (step 2's gates, step 1's flow prior, the outlier rounds, the join gate)
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: default
  # step 2: a re-found point kept only nearer its projection (8 px), above a higher SSIM
  # (0.75), on more pyramid levels (1), by the translation-only gain-bias LK, or none at all
  - name: max4
    set: {system.step2.max_px: 4}
  - name: max2
    set: {system.step2.max_px: 2}
  - name: ssim85
    set: {system.step2.tracker.ssim.threshold: 0.85}
  - name: ssim90
    set: {system.step2.tracker.ssim.threshold: 0.90}
  - name: max2_ssim85
    set: {system.step2.max_px: 2, system.step2.tracker.ssim.threshold: 0.85}
  - name: lev2_ssim85
    set: {system.step2.tracker.lk.levels: 2, system.step2.tracker.ssim.threshold: 0.85}
  - name: s2gainbias
    set: {system.step2.tracker.model: gain-bias}
  - name: off
    set: {system.step2.enabled: false}
  # step 1: no fallback to the flow where the patch fails, the patch on two levels (1), a
  # tighter gate to the flow (1.5 px)
  - name: nofallback
    set: {system.step1.prior_fallback: false}
  - name: plev2
    set: {system.step1.prior_levels: 2}
  - name: gate1
    set: {system.step1.prior_gate_px: 1.0}
  # the optimisation: a fourth, tighter outlier round; a tighter last round; a smaller Huber
  # threshold (3 px)
  - name: r6_4_2.5_1.5
    set: {system.sft.outlier_thresholds_px: "6,4,2.5,1.5"}
  - name: r6_4_2
    set: {system.sft.outlier_thresholds_px: "6,4,2"}
  - name: huber1.5
    set: {system.sft.huber_px: 1.5}
  # the join gate: new points join while the map explains at least this share of its local
  # map (0.8; 0: no gate)
  - name: join0
    set: {system.join.min_map_inliers: 0}
  - name: join0.5
    set: {system.join.min_map_inliers: 0.5}
  - name: join0.65
    set: {system.join.min_map_inliers: 0.65}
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
  system.step2.rescue_shape_weight: 0
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
