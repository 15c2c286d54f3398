# expect-key: euler.material.rho0
# expect-line: 11
# expect: must be > 0 (got -1000)
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  material:
    rho0: -1000
