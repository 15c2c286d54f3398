# A small dam break against an elastic wall (lagrange.structures) for the checkpoint/restart
# tests (tests/app/checkpoint_cli.sh): the structures' support impulse and energy split must
# restart bitwise. A soft wall (E = 1e7 Pa) keeps the step near the water's; a checkpoint every
# 50 steps.
case:
  name: ckpt_tank
  description: "small dam break against an elastic wall, for checkpoint tests"
time:
  end_time: 0.3
output:
  field_interval: 0.05
  history_interval: 0.005
  checkpoint_step_interval: 50
euler:
  origin: [0, 0, 0]
  cells: [16, 4, 16]
  h: 0.0375
  material: {c0: 30}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.2, 0.15, 0.4]}
lagrange:
  materials:
    - {name: soft, E: 1.0e7, nu: 0.3, rho: 1800}
  structures:
    - name: wall
      material: soft
      min: [0.45, 0, 0]
      max: [0.525, 0.15, 0.5]
      cells: [2, 2, 8]
      fixed_faces: {z_min: true}
