# The landslide dam end to end (tests/app/summary_cli.py): the eight 0.5 m blocks of
# tests/data/checkpoint/blocks_slope_small.yaml on a 30° plane for 0.1 s; the river region a
# 4 m x 4 m square around them in 0.25 m bins. Their volume is the 1 m cube's.
case:
  name: blocks_dam
  description: "eight blocks on a 30 degree plane, for the dam metrics and the run summary"
time:
  end_time: 0.1
output:
  history_interval: 0.005
  field_interval: 0
  checkpoint_at_end: false
lagrange:
  materials:
    - {name: rock, E: 1.0e8, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [1, 1, 1], center: [0.249, 0, 0.4313], rotation: [0, 30, 0], k: 1, m: 2,
       cohesion: false}
terrain:
  - {type: plane, point: [0, 0, 0], normal: [0.5, 0, 0.8660254], half_length_u: 5, half_length_v: 5}
contact:
  penalty_factor: 0.1
  friction_block_block: 0.3
  friction_block_terrain: 0.3
  restitution_block_block: 0.5
  restitution_block_terrain: 0.5
  skin: 0.002
metrics:
  dam: {x_min: -2, x_max: 2, y_min: -2, y_max: 2, bed_z: -1, bin: 0.25}
