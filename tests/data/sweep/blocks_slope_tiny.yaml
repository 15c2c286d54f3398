# A tiny dry case for the sweep tests (tests/app/sweep_cli.sh, docs/sweep.md): the 1 m cube of
# tests/data/checkpoint/blocks_slope_small.yaml released 2 mm deep on a 30° plane and sliding
# (mu = 0.3 < tan 30°), swept over k = 0 (one block) and k = 1 (eight 0.5 m blocks). About 1 s of
# wall time per run for 0.6 s of sliding; a checkpoint every 200 steps, so that a run killed
# mid-way has one to continue from.
case:
  name: sweep_blocks_slope
  description: "the 1 m cube sliding on a 30 degree plane, for the sweep tests"
time:
  end_time: 0.6
output:
  field_interval: 0.25
  history_interval: 0.01
  checkpoint_step_interval: 200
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
