# expect-key: lagrange.materials[0].nu
# expect-line: 8
# expect: must be > -1 and < 0.5 (got 0.5)
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.5, rho: 2500}
