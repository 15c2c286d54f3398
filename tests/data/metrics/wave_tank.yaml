# Wave metrics end to end (tests/app/summary_cli.py): a ridge of water 0.15 m above a still pool
# 0.25 m deep, across the middle of a 1.2 m long tank, collapses into two waves that run to the
# y_min and y_max walls (the "ends of the river"); the splash zone is the ridge's own strip.
case:
  name: wave_tank
  description: "ridge of water collapsing in a tank, for the wave metrics and the run summary"
time:
  end_time: 0.8
output:
  history_interval: 0.01
  field_interval: 0
  checkpoint_at_end: false
euler:
  origin: [0, 0, 0]
  cells: [12, 24, 12]
  h: 0.05
  material: {c0: 30}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: below, level: 0.25}
    - {type: box, min: [0, 0.55, 0], max: [0.6, 0.65, 0.4]}
  gauges:
    - {name: quarter, x: 0.3, y: 0.3}
metrics:
  wave:
    arrival_threshold: 0.02
    still_level: 0.25
    splash_zone: {x_min: 0, x_max: 0.6, y_min: 0.5, y_max: 0.7}
