# expect-key: euler.material.viscosty
# expect-line: 11
# expect: unknown key
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  material:
    viscosty: 0.001
