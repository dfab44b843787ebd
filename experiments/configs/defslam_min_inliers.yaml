# The DefSLAM baseline's acceptance threshold: this project's 20 inliers (both modes) against
# DefSLAM's 10, at mandala levels 3-4, seeds 1-3 (docs/results.md).
#   sdslam sweep --config experiments/configs/defslam_min_inliers.yaml --out OUT
name: defslam_min_inliers
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [3, 4]
modes: [defslam]
seeds: [1, 2, 3]
variants:
  - name: min_inliers_20
  - name: min_inliers_10
    set: {system.loss.min_inliers: 10}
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
