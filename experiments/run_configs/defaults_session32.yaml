# The SD system's defaults before session 33 (commit b82834c and earlier): step 1 from each
# point's last position, no rejected point followed on, step 2's optimisation after every
# step 1 that re-found at least 10 points (step 2.refine), Ceres for the per-frame problem,
# and a frame step 2 alone brought back taking the shape its re-found points give, without a
# pull toward the last one (step2.rescue_shape_weight 0; 1000 by default since session 35),
# and the plane start fronto-parallel (init.plane_tilt_search false; the default since
# session 37), and five iterations a round (sft.final_round_iterations 0; 15 by default since
# session 38), and a map-fit template reaching 40 px past the map's points
# (mapping.map_fit_reach_px 40; 80 by default since session 40).
# Every table of docs/results.md measured before the switch reproduces with it:
#   sdslam run --config experiments/run_configs/defaults_session32.yaml --sequence SEQ --out RUN
# (flags given with it override it; the sweep configs of those tables carry the same values
# in their run: maps).
system:
  init:
    plane_tilt_search: false
  step1:
    flow_prior: false
    prior_fallback: false
    keep_rejected: 0
  step2:
    refine: true
    rescue_shape_weight: 0
  sft:
    solver: ceres
    final_round_iterations: 0
  mapping:
    map_fit_reach_px: 40
