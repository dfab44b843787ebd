# The SD system's defaults before session 33 (commit b82834c and earlier): step 1 from each
# point's last position, no rejected point followed on, step 2's optimisation after every
# step 1 that re-found at least 10 points (step 2.refine), and Ceres for the per-frame
# problem. Every table of docs/results.md measured before the
# switch reproduces with it:
#   sdslam run --config experiments/run_configs/defaults_session32.yaml --sequence SEQ --out RUN
# (flags given with it override it; the sweep configs of those tables carry the same values
# in their run: maps).
system:
  step1:
    flow_prior: false
    prior_fallback: false
    keep_rejected: 0
  step2:
    refine: true
  sft:
    solver: ceres
