# expect-key: terrain[0].source_angle_deg
# expect-line: 9
# expect: must be > 0 and < 90 (got 95)
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials: [{name: rock, E: 1.0e10, nu: 0.25, rho: 2500}]
terrain:
  - {type: valley, source_angle_deg: 95}
