# expect-key: euler.water[0].type
# expect-line: 11
# expect: 'cylinder' is not one of: box, below
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  water:
    - {type: cylinder, radius: 1}
