# A small, quick dam break for the checkpoint/restart tests (tests/app/checkpoint_cli.sh):
# ~450 steps in about a second, a checkpoint every 50 steps.
case:
  name: ckpt_dam_break
  description: "small dam break for checkpoint tests"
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
