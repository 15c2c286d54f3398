# expect-key: euler.water[0]
# expect-line: 11
# expect: reaches beyond the Euler grid on axis x
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  water:
    - {type: box, min: [-0.1, 0, 0], max: [0.2, 0.2, 0.2]}
