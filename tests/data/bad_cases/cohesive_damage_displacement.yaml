# expect-key: lagrange.source_rock[0].damage_displacement
# expect-line: 10
# expect: must be > 0 (got 0)
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}
  source_rock:
    - {material: rock, size: [1, 1, 1], center: [0, 0, 0], k: 1, damage_displacement: 0}
