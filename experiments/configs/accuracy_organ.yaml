# The accuracy issue's organ bar: the SD system on the low-texture organ, levels 1-3, 3 seeds,
# 300 frames at 640x480, sequential; the defaults against the window adjustment of the rest
# shape (slam/deformation/window_ba.h) and against the chosen start (accuracy_start.yaml's
# variant: the refined NRSfM start kept when its replay beats a plane's, later templates
# refused above 8 deg of tilt against the map), and against the defaults before session 33
# (previous: experiments/run_configs/defaults_session32.yaml's values). The bar: rmse_mm <= 1.5
# on every run and camera_surface_rot_deg under 5.
#   sdslam sweep --config experiments/configs/accuracy_organ.yaml --out OUT
name: accuracy_organ
description: SD mode, organ levels 1-3, 3 seeds, the defaults, the window adjustment, the chosen start, the defaults before session 33
frames: 300
width: 640
height: 480
scenes: [organ]
levels: [1, 2, 3]
modes: [sd]
seeds: [1, 2, 3]
variants:
  - name: default
  - name: window
    set: {system.mapping.window.enabled: true}
  - name: chosen_start
    set:
      system.mapping.initial_plane: false
      system.mapping.isometric_refine: true
      system.init.choose: true
      system.mapping.max_template_tilt_deg: 8
  - name: previous                 # the defaults before session 33
    set:
      system.step1.flow_prior: false
      system.step1.prior_fallback: false
      system.step1.keep_rejected: 0
      system.step2.refine: true
      system.step2.rescue_shape_weight: 0
      system.sft.solver: ceres
      system.init.plane_tilt_search: false
      system.sft.final_round_iterations: 0
      system.mapping.map_fit_reach_px: 40
run:
  system.sequential: true
slurm:
  time: "00:40:00"
  cpus: 2
  mem: 2G
