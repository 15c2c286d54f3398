# blocks_slope_small.yaml with weak cohesive planes (12 kPa) that break as the cube slides (4 pairs
# released by step 187, 8 by step 766: before and after the checkpoint of step 200): the
# releases and the contact hand-over on distributed blocks across a restart. A small dry case with contact for the checkpoint/restart tests (tests/app/checkpoint_cli.sh):
# eight 0.5 m blocks (a 1 m cube cut once per axis) released 2 mm deep on a 30°
# plane, sliding (mu = 0.3 < tan 30°) and rocking against each other with contact damping; the
# 2 mm Verlet skin rebuilds the contact lists often. About 2200 steps in 1-2 s, a
# checkpoint every 200 steps.
case:
  name: ckpt_blocks_slope_bonded
  description: "eight blocks sliding on a 30 degree plane, for checkpoint tests"
time:
  end_time: 0.5
output:
  field_interval: 0.05
  history_interval: 0.005
  checkpoint_step_interval: 200
lagrange:
  materials:
    - {name: rock, E: 1.0e8, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [1, 1, 1], center: [0.249, 0, 0.4313], rotation: [0, 30, 0], k: 1, m: 2,
       cohesion: true, tensile_strength: 1.2e4, shear_strength: 1.2e4}
terrain:
  - {type: plane, point: [0, 0, 0], normal: [0.5, 0, 0.8660254], half_length_u: 5, half_length_v: 5}
contact:
  penalty_factor: 0.1
  friction_block_block: 0.3
  friction_block_terrain: 0.3
  restitution_block_block: 0.5
  restitution_block_terrain: 0.5
  skin: 0.002
