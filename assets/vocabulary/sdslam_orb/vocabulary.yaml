# sdslam vocabulary
command: "/work/main/build/bin/sdslam vocabulary --sequences exploration_906 heart_905 mandala_901 mandala_902 mandala_903 organ_904 --every 3 --out /work/main/assets/vocabulary/sdslam_orb"
sequences:
  - sequence: exploration_906
    frames_used: 45
  - sequence: heart_905
    frames_used: 50
  - sequence: mandala_901
    frames_used: 50
  - sequence: mandala_902
    frames_used: 50
  - sequence: mandala_903
    frames_used: 50
  - sequence: organ_904
    frames_used: 50
frames: 295
descriptors: 293512
words: 9996
nodes: 11107
seconds: 25.8098152
config:
  every: 3
  branching: 10
  depth: 4
  max_iterations: 10
  seed: 1
  orb:
    features: 1000
    scale_factor: 1.2
    levels: 8
    fast_threshold: 20
    min_fast_threshold: 7
    edge_threshold: 19
