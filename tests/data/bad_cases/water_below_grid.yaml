# expect-key: euler.water[0].level
# expect-line: 11
# expect: water outside the grid
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  water:
    - {type: below, level: -1}
