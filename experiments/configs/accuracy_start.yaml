# The accuracy issue's mandala measurement (as accuracy.yaml: levels 0-4, 8 seeds, 300 frames
# at 640x480, sequential) for the chosen start: the NRSfM start with the isometric refinement,
# replayed against a plane over the first keyframes' frames and kept only when it explains the
# tracks better (init.choose, docs/system.md), and later NRSfM templates refused when they
# turn the surface by more than 8 deg against the map. 40 runs; compare with accuracy.yaml's.
#   sdslam sweep --config experiments/configs/accuracy_start.yaml --out OUT
name: accuracy_start
description: SD mode, mandala levels 0-4, 8 seeds, the chosen start
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [0, 1, 2, 3, 4]
modes: [sd]
seeds: [1, 2, 3, 4, 5, 6, 7, 8]
variants:
  - name: chosen_start
    set:
      system.mapping.initial_plane: false
      system.mapping.isometric_refine: true
      system.init.choose: true
      system.mapping.max_template_tilt_deg: 8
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
  # The SD defaults before session 33 (experiments/run_configs/defaults_session32.yaml),
  # which this sweep's tables predate; a variant's `set` overrides them.
  system.step1.flow_prior: false
  system.step1.prior_fallback: false
  system.step1.keep_rejected: 0
  system.step2.refine: true
  system.step2.rescue_shape_weight: 0
  system.sft.solver: ceres
  # The defaults before the map-fit and join gates (commit dba85cd), which this sweep's
  # tables predate; a variant's `set` overrides them.
  system.mapping.map_fit_only_when_needed: false
  system.join.min_map_inliers: 0
  system.mapping.map_fit_lift_outside_above: 0
  system.join.lift_outside_above: 0
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
