# expect-key: gravity
# expect-line: 6
# expect: needs gravity along -z
case: {name: bad}
time: {end_time: 1}
gravity: [1, 0, -9.81]
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  water:
    - {type: below, level: 0.2}
