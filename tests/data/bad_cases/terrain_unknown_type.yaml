# expect-key: terrain[0].type
# expect-line: 7
# expect: 'cone' is not one of: plane, chute, valley, tank, file
case: {name: bad}
time: {end_time: 1}
terrain:
  - {type: cone, height: 3}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
