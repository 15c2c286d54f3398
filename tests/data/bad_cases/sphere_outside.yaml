# expect-key: euler.water[0]
# expect-line: 11
# expect: the sphere reaches beyond the Euler grid on axis z
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  water:
    - {type: sphere, center: [0.2, 0.2, 0.35], radius: 0.1}
