# Relocalisation (paper III-C) on the exploration scene: the view is lost for 10 % of the
# sequence (frames 126-155 of 300: the lens covered, or the endoscope pulled out to ~0.3 m and
# back) and returns over tissue seen before. Each mode with relocalisation (the default) and
# without it (a new map after 10 lost frames, the behaviour before relocalisation existed).
name: relocalisation
description: exploration, covered lens and pull-out, with and without relocalisation; both modes
frames: 300
width: 640
height: 480
scenes: [exploration]
modes: [sd, defslam]
seeds: [1, 2, 3]
variants:
  - name: cover
  - name: cover_no_reloc
    set:
      system.relocalisation.enabled: false
  - name: pullout
    set:
      lost_mode: pullout
  - name: pullout_no_reloc
    set:
      lost_mode: pullout
      system.relocalisation.enabled: false
run:
  system.sequential: true
slurm:
  time: "00:30:00"
  cpus: 2
  mem: 2G
