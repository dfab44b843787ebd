# The DefSLAM baseline's features: OpenCV's ORB (the strongest corners of each level) against
# ORB-SLAM's distribution (FAST 20, FAST 7 where a 30-pixel cell has none, each level's share
# spread over the image; system.defslam.orb.spread_candidates), mandala levels 3-4, 3 seeds.
#   sdslam sweep --config experiments/configs/defslam_spread.yaml --out OUT
name: defslam_spread
description: the baseline's ORB features, OpenCV's strongest vs spread as ORB-SLAM's extractor
frames: 300
width: 640
height: 480
scenes: [mandala]
levels: [3, 4]
modes: [defslam]
seeds: [1, 2, 3]
variants:
  - name: opencv
  - name: spread
    set: {system.defslam.orb.spread_candidates: 5}
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
